// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// A global image-motion estimate that needs no motion prediction (issue 12,
// acquisition): the dominant shift between the previous and the current left
// image at a coarse scale (phase correlation, cv::phaseCorrelate, on an
// area-averaged thumbnail), turned into the camera rotation that causes it.
// A rotation moves every pixel by about the same amount (f * angle), which is
// what defeats a constant-velocity prediction at the onset of a corner;
// translation moves near pixels most and mostly averages out.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "vo/camera.h"

namespace vo {
namespace internal {

struct ImageShift {
  bool valid = false;
  Eigen::Vector2d shift_px = Eigen::Vector2d::Zero();  ///< level-0 px, curr - prev
  double response = 0.0;  ///< phase-correlation peak response, [0, 1]
};

class ImageMotionEstimator {
 public:
  /// thumbnail_width: width (px) of the thumbnails correlated, >= 32.
  explicit ImageMotionEstimator(int thumbnail_width = 256) : width_(thumbnail_width) {}
  /// Shift of `curr` relative to `prev` (same size CV_8UC1 images).
  ImageShift Estimate(const cv::Mat& prev, const cv::Mat& curr);

 private:
  void Thumbnail(const cv::Mat& image, cv::Mat* out);
  int width_;
  cv::Mat small_, prev_f_, curr_f_, window_;
};

/// `image` (CV_8UC1) area-averaged to at most `width` columns (never larger,
/// each side at least `min_side`), as CV_32F: the input of cv::phaseCorrelate.
/// `scratch` keeps the 8-bit thumbnail's buffer between calls.
void FloatThumbnail(const cv::Mat& image, int width, int min_side, cv::Mat* scratch, cv::Mat* out);

/// The rotation T_prev_curr (no translation) that moves the principal point's
/// ray by `shift_px` in the current image (small-angle inverse of the
/// projection: a yaw w_y moves it by -fx tan(w_y), a pitch w_x by fy tan(w_x)).
Eigen::Matrix3d RotationFromImageShift(const Eigen::Vector2d& shift_px, const StereoCamera& camera);

}  // namespace internal
}  // namespace vo
