// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Brown's lens distortion model (Johansson 3.3, eqs. 3.10-3.11).
//
// NOTATION MAP. The thesis writes the radial coefficients Q1, Q2, Q3 and the
// tangential (decentering) coefficients L1, L2. Comparing eq. 3.10/3.11 with
// OpenCV's model term by term (L1 multiplies 2 x y in x and r^2 + 2 y^2 in y):
//   Q1 = k1, Q2 = k2, Q3 = k3, L1 = p1, L2 = p2      (vo::Distortion fields).
// The thesis states the model in pixels around the distortion centre; like
// OpenCV we evaluate it on NORMALISED coordinates x = (u - cx) / fx,
// y = (v - cy) / fy, which only rescales the coefficients and keeps them
// interchangeable with calibrateCamera() output.
//
// Forward model (ideal -> distorted), r^2 = x^2 + y^2:
//   x_d = x (1 + Q1 r^2 + Q2 r^4 + Q3 r^6) + 2 L1 x y + L2 (r^2 + 2 x^2)
//   y_d = y (1 + Q1 r^2 + Q2 r^4 + Q3 r^6) + L1 (r^2 + 2 y^2) + 2 L2 x y
// The inverse (distorted -> ideal, what the thesis needs to "correct the
// detected feature coordinates") has no closed form and is solved iteratively.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "vo/camera.h"
#include "vo/status.h"

namespace vo {

/// Builds a vo::Distortion from the thesis' coefficient names (see map above).
Distortion DistortionFromBrown(double Q1, double Q2, double Q3, double L1, double L2);

/// Forward model on normalised coordinates: ideal -> distorted.
Eigen::Vector2d DistortNormalized(const Distortion& d, const Eigen::Vector2d& x_ideal);

/// Inverse model on normalised coordinates by Gauss-Newton on the forward model
/// (starting from x_d). Stops when the step is below `tolerance` or after
/// `max_iterations`. Returns false (and the last iterate in *x_ideal) when it did
/// not converge or produced non-finite values, e.g. far outside the calibrated
/// field of view where the polynomial folds back.
bool UndistortNormalized(const Distortion& d, const Eigen::Vector2d& x_distorted,
                         Eigen::Vector2d* x_ideal, int max_iterations = 30,
                         double tolerance = 1e-14);

/// Pixel versions with the camera's own K for both the ideal and distorted
/// image (OpenCV's undistortPoints(..., P = K) convention).
Eigen::Vector2d DistortPixel(const PinholeCamera& camera, const Eigen::Vector2d& uv_ideal);
bool UndistortPixel(const PinholeCamera& camera, const Eigen::Vector2d& uv_distorted,
                    Eigen::Vector2d* uv_ideal);

/// Undistorts many pixels; fails (naming the first bad index) only when the
/// camera is invalid or a point does not converge.
Status UndistortPixels(const PinholeCamera& camera,
                       const std::vector<Eigen::Vector2d>& uv_distorted,
                       std::vector<Eigen::Vector2d>* uv_ideal);

/// Remap tables for cv::remap: for every pixel (u, v) of the UNDISTORTED output
/// image (intrinsics `camera`, same size) the distorted source position, CV_32FC1
/// each. Pixels that map outside the source get -1 (remap then uses the border).
Status BuildUndistortMaps(const PinholeCamera& camera, cv::Mat* map_x, cv::Mat* map_y);

/// Convenience: BuildUndistortMaps + bilinear cv::remap of an 8-bit image.
Status UndistortImage(const PinholeCamera& camera, const cv::Mat& distorted,
                      cv::Mat* undistorted);

}  // namespace vo
