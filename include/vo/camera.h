// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Camera models and calibration.
//
// * StereoCamera: a RECTIFIED pinhole stereo pair (what every stage consumes):
//   both cameras share fx, fy, cx, cy; the right camera sits at x = +baseline in
//   the left camera frame, so a point p_cam = (X, Y, Z) projects to
//   left  (fx X/Z + cx, fy Y/Z + cy) and right (fx (X - b)/Z + cx, fy Y/Z + cy);
//   disparity d = u_left - u_right = fx b / Z > 0.
// * CalibratedStereo: two general pinholes with radial-tangential (Brown)
//   distortion and the pose between them; StereoRectifier turns it into a
//   StereoCamera plus remap tables (OpenCV stereoRectify/initUndistortRectifyMap).
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "vo/status.h"

namespace vo {

/// Rectified pinhole stereo. Units: pixels, baseline in metres.
struct StereoCamera {
  double fx = 0.0;  ///< px, > 0
  double fy = 0.0;  ///< px, > 0
  double cx = 0.0;  ///< px, inside [0, width)
  double cy = 0.0;  ///< px, inside [0, height)
  double baseline = 0.0;  ///< metres, > 0 (right camera at +x)
  int width = 0;    ///< image columns, > 0
  int height = 0;   ///< image rows, > 0

  /// Rejects non-positive or non-finite focal lengths/baseline, a principal
  /// point outside the image and non-positive sizes; the message names the field.
  Status Validate() const;
  /// Validate() plus: the images have this camera's size (names both sizes).
  Status ValidateImages(const cv::Mat& left, const cv::Mat& right) const;

  /// Left-image projection of p_cam (Z must be > 0).
  Eigen::Vector2d ProjectLeft(const Eigen::Vector3d& p_cam) const;
  /// Right-image projection of p_cam.
  Eigen::Vector2d ProjectRight(const Eigen::Vector3d& p_cam) const;
  /// Triangulates a rectified correspondence (disparity > 0) by the standard
  /// Z = fx b / d; returns false for non-positive disparity.
  bool Triangulate(const Eigen::Vector2d& left, const Eigen::Vector2d& right,
                   Eigen::Vector3d* p_cam) const;
  /// 3x3 intrinsic matrix K.
  Eigen::Matrix3d K() const;
  /// 3x4 projection matrices in the left camera frame: P_left = K[I|0],
  /// P_right = K[I|-b e_x].
  Eigen::Matrix<double, 3, 4> ProjectionLeft() const;
  Eigen::Matrix<double, 3, 4> ProjectionRight() const;
  /// Fundamental matrix mapping left points to right epipolar lines
  /// (x_right^T F x_left = 0), from the projection matrices (F = [e']x P' P+).
  Eigen::Matrix3d FundamentalLeftRight() const;
};

/// Radial-tangential (Brown-Conrady) distortion, OpenCV's order k1 k2 p1 p2 k3.
struct Distortion {
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;
  bool IsZero() const;
};

/// A single general pinhole camera with distortion.
struct PinholeCamera {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  Distortion distortion;
  int width = 0, height = 0;
  /// `which` names the camera in messages ("left", "cam1").
  Status Validate(const std::string& which) const;
};

/// Two calibrated, unrectified cameras. T_right_left maps left-camera points
/// into the right camera frame.
struct CalibratedStereo {
  PinholeCamera left;
  PinholeCamera right;
  Eigen::Isometry3d T_right_left = Eigen::Isometry3d::Identity();
  Status Validate() const;
};

/// Rectifies raw stereo pairs (OpenCV stereoRectify with alpha = 0, i.e. only
/// valid pixels, and initUndistortRectifyMap). Thread-safe after Create().
class StereoRectifier {
 public:
  static StatusOr<StereoRectifier> Create(const CalibratedStereo& calibration);

  /// The rectified camera of the output images.
  const StereoCamera& camera() const { return camera_; }
  /// Rotation from the raw left camera frame into the rectified left frame
  /// (p_rect = R_rect_raw * p_raw).
  const Eigen::Matrix3d& R_rectleft_rawleft() const { return R_left_; }

  /// Remaps a raw pair (CV_8UC1, the calibrated size) into rectified images.
  Status Rectify(const cv::Mat& raw_left, const cv::Mat& raw_right,
                 cv::Mat* left, cv::Mat* right) const;

 private:
  StereoCamera camera_;
  Eigen::Matrix3d R_left_ = Eigen::Matrix3d::Identity();
  cv::Size raw_size_;
  cv::Mat map_lx_, map_ly_, map_rx_, map_ry_;
};

}  // namespace vo
