// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Linearisation of a CAHV / CAHVOR / CAHVORE stereo pair into an
// epipolar-aligned CAHV pair and the remap tables that resample raw images
// into it (what JPL's stereo does before correlating; docs/cahv.md):
//
// * one rotation for both cameras: H' along the baseline C_right - C_left,
//   A' the mean of the two A axes made orthogonal to H', V' = A' x H';
// * the output keeps the left model's size (or CahvRectifyOptions::width,
//   height); the focal lengths and principal point are chosen so that the
//   output field of view is the one covered by both inputs
//   (CahvCoverage::kValid: every output pixel sees both raw images, no black
//   borders, as StereoRectifier's alpha = 0) or by either of them
//   (CahvCoverage::kAll: every raw pixel appears), from rays of pixels along
//   the four raw image edges;
// * the rectified models are CAHV: C_i, A = A', H = fx H' + cx A',
//   V = fy V' + cy A', i.e. vo::StereoCamera{fx, fy, cx, cy, |C_r - C_l|}.
// A CAHV pair that is already an aligned pinhole (C = 0 and (b, 0, 0), A = z,
// H = (fx, 0, cx), V = (0, fy, cy), both the same, output of the input size)
// is passed through exactly: StereoCamera{fx, fy, cx, cy, b} to the bit, and
// identity maps. Same shape as vo::StereoRectifier.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "vo/camera.h"
#include "vo/camera/cahv.h"
#include "vo/status.h"

namespace vo {

enum class CahvCoverage {
  kValid,  ///< every output pixel sees both raw images (default)
  kAll,    ///< every raw pixel of either image is in the output
};

struct CahvRectifyOptions {
  CahvCoverage coverage = CahvCoverage::kValid;
  int width = 0;   ///< output columns; 0 = the left model's Dimensions; 0..100000
  int height = 0;  ///< output rows; 0 = the left model's Dimensions; 0..100000
  /// Half field of view at most, degrees, (0, 89]: wide CAHVORE lenses see
  /// beyond what one pinhole image can hold.
  double max_half_angle_deg = 75.0;
  /// Distance (metres, > 0) of the point along each output ray that is
  /// projected into the raw image: CAHVORE's pupil moves with the angle, so
  /// its rays do not all meet in C; CAHV and CAHVOR do not depend on it.
  double range_m = 1000.0;
  int edge_samples = 65;  ///< rays per raw image edge for the field of view, >= 2
  Status Validate() const;
};

/// Rectifies raw stereo pairs taken through CAHV-family models.
/// Thread-safe after Create().
class CahvStereoRectifier {
 public:
  /// Both models need Dimensions (width, height > 0). Errors: invalid
  /// models or options, zero baseline, a baseline along the viewing axis
  /// (vertical or forward stereo: Unimplemented), the right camera not to
  /// the right of the left one, no common field of view.
  static StatusOr<CahvStereoRectifier> Create(const CahvFamilyModel& left,
                                              const CahvFamilyModel& right,
                                              const CahvRectifyOptions& options = {});

  /// The rectified pinhole pair of the output images.
  const StereoCamera& camera() const { return camera_; }
  /// The rectified left / right models (CAHV, in the models' world frame).
  const CahvModel& rectified_left() const { return rect_left_; }
  const CahvModel& rectified_right() const { return rect_right_; }
  /// Rotation from the models' world frame into the rectified left camera
  /// frame: p_rectleft = R_rect_world * (p_world - C_left).
  const Eigen::Matrix3d& R_rect_world() const { return R_rect_world_; }
  /// Rotation from the raw left camera frame (x = H', z = A of the left
  /// model, y = z x x; mrcal's convention) into the rectified left frame.
  const Eigen::Matrix3d& R_rectleft_rawleft() const { return R_rect_rawleft_; }
  /// Raw image sizes the models describe.
  cv::Size raw_left_size() const { return raw_left_; }
  cv::Size raw_right_size() const { return raw_right_; }
  /// cv::remap tables (CV_32FC1, output size): raw pixel of each output pixel,
  /// -1 where the model has no projection.
  const cv::Mat& map_left_x() const { return map_lx_; }
  const cv::Mat& map_left_y() const { return map_ly_; }
  const cv::Mat& map_right_x() const { return map_rx_; }
  const cv::Mat& map_right_y() const { return map_ry_; }

  /// Remaps a raw pair (CV_8UC1, the models' sizes) into rectified images
  /// (bilinear, black outside the raw image).
  Status Rectify(const cv::Mat& raw_left, const cv::Mat& raw_right, cv::Mat* left,
                 cv::Mat* right) const;

 private:
  StereoCamera camera_;
  CahvModel rect_left_, rect_right_;
  Eigen::Matrix3d R_rect_world_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_rect_rawleft_ = Eigen::Matrix3d::Identity();
  cv::Size raw_left_, raw_right_;
  cv::Mat map_lx_, map_ly_, map_rx_, map_ry_;
};

}  // namespace vo
