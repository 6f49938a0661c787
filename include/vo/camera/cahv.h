// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// JPL's CAHV-family camera models (docs/cahv.md):
//
// * CahvModel: Yakimovsky & Cunningham, "A system for extracting
//   three-dimensional measurements from a stereo pair of TV cameras", CGIP 7
//   (1978). C centre, A unit axis, H = hs H' + hc A, V = vs V' + vc A; a point
//   P images at x = (P-C).H / (P-C).A, y = (P-C).V / (P-C).A.
// * CahvorModel: CAHV plus radial distortion about the optical axis O with
//   coefficients R = (r0, r1, r2) (Gennery, "Least-squares camera calibration
//   including lens distortion and automatic editing of calibration points",
//   2001; restated as the perspective case of Gennery, IJCV 68(3) 2006).
// * CahvoreModel: CAHVOR plus a moving entrance pupil E = (e0, e1, e2) and the
//   linearity L that selects the image-side mapping chi(theta): L = 1
//   perspective (chi = tan theta), L = 0 fisheye (chi = theta), other L in
//   [-1, 1] general (chi = tan(L theta)/L for L > 0, sin(L theta)/L for L < 0)
//   (Gennery, "Generalized camera calibration including fish-eye lenses", IJCV
//   68(3):239-266, 2006).
//
// Frames: every vector is in the model's own "world" frame (the frame the file
// was written in); pixels have the centre of the first pixel at (0, 0), x to
// the right (columns), y down (rows), as in OpenCV and vo::StereoCamera.
// All functions are pure and thread-safe. Project/Unproject return false
// (never throw, never abort) when the point or pixel is outside the model's
// domain (behind the camera, beyond the lens's monotonic range, no Newton
// convergence); outputs are then unspecified.
#pragma once

#include <string>
#include <variant>

#include <Eigen/Core>

#include "vo/status.h"

namespace vo {

/// A ray of a camera model: points origin + t * direction, t > 0; direction is
/// a unit vector. For CAHV and CAHVOR the origin is C; for CAHVORE it moves
/// along O with the angle of incidence (the entrance pupil).
struct CameraRay {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

/// Jacobian of a projection: d(pixel) / d(point), 2x3.
using ProjectJacobian = Eigen::Matrix<double, 2, 3>;
/// Jacobian of an unprojection: d(direction or origin) / d(pixel), 3x2.
using UnprojectJacobian = Eigen::Matrix<double, 3, 2>;

/// Linear CAHV model (Yakimovsky & Cunningham 1978).
struct CahvModel {
  Eigen::Vector3d C = Eigen::Vector3d::Zero();   ///< centre of projection, metres
  Eigen::Vector3d A = Eigen::Vector3d::UnitZ();  ///< unit axis (image plane normal)
  Eigen::Vector3d H = Eigen::Vector3d::UnitX();  ///< hs H' + hc A, pixels
  Eigen::Vector3d V = Eigen::Vector3d::UnitY();  ///< vs V' + vc A, pixels
  int width = 0;   ///< image columns ("Dimensions"), >= 0 (0 = unknown)
  int height = 0;  ///< image rows, >= 0 (0 = unknown)

  /// Finite vectors, |A| = 1 within 1e-6, H and V not parallel to A and
  /// A.(H x V) > 0 (x right, y down, A forward); `which` names the model.
  Status Validate(const std::string& which = "cahv") const;
  /// x = (P-C).H / (P-C).A, y = (P-C).V / (P-C).A (Yakimovsky & Cunningham
  /// 1978); false when (P-C).A <= 0. `J`: d pixel / d P.
  bool Project(const Eigen::Vector3d& P, Eigen::Vector2d* pixel,
               ProjectJacobian* J = nullptr) const;
  /// Ray through a pixel: direction ~ (H - xA) x (V - yA), the line where the
  /// two planes of constant x and y meet; origin C. `J_dir`: d direction /
  /// d pixel. Always succeeds for a valid model.
  bool Unproject(const Eigen::Vector2d& pixel, CameraRay* ray,
                 UnprojectJacobian* J_dir = nullptr) const;
  /// hs = |A x H|, hc = A.H, vs = |A x V|, vc = A.V (the pinhole-equivalent
  /// fx, cx, fy, cy of the model).
  double hs() const;
  double hc() const;
  double vs() const;
  double vc() const;
};

/// CAHVOR: CAHV + radial distortion about O (Gennery 2001/2006).
struct CahvorModel {
  CahvModel cahv;
  Eigen::Vector3d O = Eigen::Vector3d::UnitZ();  ///< unit optical axis, O.A > 0
  Eigen::Vector3d R = Eigen::Vector3d::Zero();   ///< r0, r1, r2 (dimensionless)

  Status Validate(const std::string& which = "cahvor") const;
  /// zeta = (P-C).O, lambda = (P-C) - zeta O, tau = lambda.lambda / zeta^2,
  /// mu = r0 + r1 tau + r2 tau^2, P' = P + mu lambda, then CAHV of P'
  /// (Gennery 2006, the CAHVORE equations with L = 1, E = 0). False when zeta <= 0 or
  /// beyond the distortion's monotonic range (d|lambda'|/d|lambda| <= 0).
  bool Project(const Eigen::Vector3d& P, Eigen::Vector2d* pixel,
               ProjectJacobian* J = nullptr) const;
  /// CAHV ray r' of the pixel, then the undistorted tangent u of the angle to
  /// O from u (1 + r0 + r1 u^2 + r2 u^4) = u' (Newton, tolerance 1e-14 in u,
  /// at most 50 iterations). False when r'.O <= 0, the derivative is not
  /// positive or Newton does not converge.
  bool Unproject(const Eigen::Vector2d& pixel, CameraRay* ray,
                 UnprojectJacobian* J_dir = nullptr) const;
};

/// CAHVORE: CAHVOR + moving entrance pupil and linearity (Gennery 2006).
struct CahvoreModel {
  CahvModel cahv;
  Eigen::Vector3d O = Eigen::Vector3d::UnitZ();  ///< unit optical axis, O.A > 0
  Eigen::Vector3d R = Eigen::Vector3d::Zero();   ///< r0, r1, r2
  Eigen::Vector3d E = Eigen::Vector3d::Zero();   ///< e0, e1, e2, metres
  double linearity = 1.0;  ///< L in [-1, 1]: 1 perspective, 0 fisheye

  Status Validate(const std::string& which = "cahvore") const;
  /// Gennery 2006 section 3: the incidence angle theta solves
  /// zeta sin(theta) - lambda cos(theta) = (theta - sin(theta)) e(theta),
  /// e(theta) = e0 + e1 theta^2 + e2 theta^4 (the ray leaves the pupil at
  /// C + s O, s = (theta / sin(theta) - 1) e(theta)); chi(theta) by L;
  /// mu = r0 + r1 chi^2 + r2 chi^4; P' = (lambda / chi) O + (1 + mu) lambda_vec;
  /// CAHV of P'. Newton on theta from atan2(lambda, zeta), tolerance 1e-13 rad,
  /// at most 50 iterations. False when zeta and lambda are both ~0, |L| theta
  /// >= pi/2, Newton fails, or P'.A <= 0.
  bool Project(const Eigen::Vector3d& P, Eigen::Vector2d* pixel,
               ProjectJacobian* J = nullptr) const;
  /// CAHV ray r' of the pixel, chi from (1 + r0) chi + r1 chi^3 + r2 chi^5 =
  /// |lambda'| / zeta' (Newton, tolerance 1e-14, at most 50 iterations),
  /// theta = chi^-1(chi) by L, origin C + s(theta) O, direction
  /// sin(theta) lambda'/|lambda'| + cos(theta) O. `J_dir`, `J_origin`:
  /// derivatives by the pixel. False when r'.O <= 0, |L chi| > 1 for L < 0,
  /// the polynomial is not increasing or Newton does not converge.
  bool Unproject(const Eigen::Vector2d& pixel, CameraRay* ray,
                 UnprojectJacobian* J_dir = nullptr,
                 UnprojectJacobian* J_origin = nullptr) const;
};

/// The kind of a model read from a file (by the keys present).
enum class CahvKind { kCahv, kCahvor, kCahvore };
/// "CAHV", "CAHVOR", "CAHVORE".
const char* CahvKindName(CahvKind kind);

/// Any CAHV-family model (what a .cahv/.cahvor/.cahvore file holds).
struct CahvFamilyModel {
  std::variant<CahvModel, CahvorModel, CahvoreModel> model;

  CahvKind kind() const;
  /// The linear part (C, A, H, V, width, height).
  const CahvModel& cahv() const;
  Status Validate(const std::string& which) const;
  bool Project(const Eigen::Vector3d& P, Eigen::Vector2d* pixel,
               ProjectJacobian* J = nullptr) const;
  bool Unproject(const Eigen::Vector2d& pixel, CameraRay* ray) const;
};

}  // namespace vo
