// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "pipeline/stereo_order.h"

#include "pipeline/image_motion.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace vo {
namespace internal {
namespace {

constexpr int kThumbnailWidth = 512;   // px; keeps ~0.4 of KITTI's disparity resolution
constexpr int kStrips = 6;             // over the lower 3/4 of the image
constexpr double kMinResponse = 0.05;  // phase-correlation peak of a usable strip
constexpr double kMinShiftPx = 1.0;    // thumbnail px

}  // namespace

StereoOrderVerdict CheckStereoOrder(const cv::Mat& left, const cv::Mat& right) {
  StereoOrderVerdict v;
  if (left.empty() || left.size() != right.size() || left.type() != CV_8UC1 ||
      right.type() != CV_8UC1 || left.cols < 64 || left.rows < 64) {
    return v;
  }
  cv::Mat scratch, lf, rf, window;
  FloatThumbnail(left, kThumbnailWidth, 32, &scratch, &lf);
  FloatThumbnail(right, kThumbnailWidth, 32, &scratch, &rf);
  const cv::Size size = lf.size();
  const int top = size.height / 4;
  const int strip_h = (size.height - top) / kStrips;
  if (strip_h < 8) return v;
  for (int k = 0; k < kStrips; ++k) {
    const cv::Rect roi(0, top + k * strip_h, size.width, strip_h);
    if (window.size() != roi.size()) cv::createHanningWindow(window, roi.size(), CV_32F);
    double response = 0.0;
    const cv::Point2d d = cv::phaseCorrelate(lf(roi), rf(roi), window, &response);
    if (!std::isfinite(d.x) || !(response >= kMinResponse) || std::abs(d.x) < kMinShiftPx) {
      continue;
    }
    ++v.strips_measured;
    if (d.x > 0.0) ++v.strips_positive;
  }
  v.swapped = v.strips_measured >= 2 && 4 * v.strips_positive >= 3 * v.strips_measured;
  return v;
}

}  // namespace internal
}  // namespace vo
