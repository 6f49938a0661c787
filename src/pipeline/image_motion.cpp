// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "pipeline/image_motion.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "vo/geometry/so3.h"

namespace vo {
namespace internal {

void FloatThumbnail(const cv::Mat& image, int width, int min_side, cv::Mat* scratch,
                    cv::Mat* out) {
  const double s = std::min(1.0, static_cast<double>(width) / image.cols);
  const int w = std::max(min_side, static_cast<int>(std::lround(image.cols * s)));
  const int h = std::max(min_side, static_cast<int>(std::lround(image.rows * s)));
  cv::resize(image, *scratch, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  scratch->convertTo(*out, CV_32F);
}

void ImageMotionEstimator::Thumbnail(const cv::Mat& image, cv::Mat* out) {
  FloatThumbnail(image, width_, 8, &small_, out);
}

ImageShift ImageMotionEstimator::Estimate(const cv::Mat& prev, const cv::Mat& curr) {
  ImageShift r;
  if (prev.empty() || curr.empty() || prev.size() != curr.size() || prev.type() != CV_8UC1 ||
      curr.type() != CV_8UC1 || prev.cols < 16 || prev.rows < 16) {
    return r;
  }
  Thumbnail(prev, &prev_f_);
  Thumbnail(curr, &curr_f_);
  if (window_.size() != prev_f_.size()) cv::createHanningWindow(window_, prev_f_.size(), CV_32F);
  double response = 0.0;
  const cv::Point2d d = cv::phaseCorrelate(prev_f_, curr_f_, window_, &response);
  const double sx = static_cast<double>(prev.cols) / prev_f_.cols;
  const double sy = static_cast<double>(prev.rows) / prev_f_.rows;
  r.shift_px = Eigen::Vector2d(d.x * sx, d.y * sy);
  r.response = response;
  r.valid = r.shift_px.allFinite() && std::isfinite(response);
  return r;
}

Eigen::Matrix3d RotationFromImageShift(const Eigen::Vector2d& shift_px,
                                       const StereoCamera& camera) {
  // p_curr = R^T p_prev for T_prev_curr = (R, 0); the principal ray z maps to
  // R^T z ≈ (-w_y, w_x, 1) for R = Exp(w) (types.h).
  const double wy = -std::atan(shift_px.x() / camera.fx);
  const double wx = std::atan(shift_px.y() / camera.fy);
  return ExpSO3(Eigen::Vector3d(wx, wy, 0.0));
}

}  // namespace internal
}  // namespace vo
