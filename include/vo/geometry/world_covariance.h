// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The covariance of T_world_curr along a chain of motions (issue 16), in the
// convention of types.h (right perturbation, [dtheta; dt]).
//
// Two parts:
// * the motions' own errors, taken independent from frame to frame and
//   composed to first order with the adjoint (ComposeCovariance, so3.h);
// * a model error shared by every motion of a run: one relative scale error
//   s of all translations, s ~ N(0, scale_sigma^2). Its effect on the world
//   pose is J s with J propagated like a perturbation,
//     J_curr = Ad(T_prev_curr^-1) J_prev + [0; R^T t]   (T_prev_curr = (R, t)),
//   and it adds scale_sigma^2 J J^T. A stereo rig's baseline and focal length
//   are calibrated once, a disparity offset persists over many frames, and a
//   front end's small depth bias has one sign: errors like these do not
//   average out along a run, so the independent part alone grows as the
//   square root of the distance where the real error grows linearly
//   (session 9: best on 20 seeds of drive at 2 DN, mean world NEES 28-33 at
//   frames 100-300 with a calibrated motion NEES of 5.2-6.0 per run; the
//   along-track error was 5-10 sigma, the other axes within 2 sigma);
// * optionally a second shared error: one rotation rate b per metre travelled
//   (3 axes, camera frame, b ~ N(0, rotation_sigma^2 I)), each motion
//   rotated by Exp(|t| b). Its Jacobian (6 x 3) is propagated the same way,
//     K_curr = Ad(T_prev_curr^-1) K_prev + [|t| I; 0],
//   and it adds rotation_sigma^2 K K^T. A front end whose flow is biased the
//   same way on every frame (session 25: the ground plane's features drift
//   with its foreshortening, a pitch of -1e-5 rad per metre on the synthetic
//   drive) turns the world pose by a growing angle, and the position error
//   it causes grows as the distance squared.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "vo/geometry/so3.h"
#include "vo/types.h"

namespace vo {

class WorldCovarianceChain {
 public:
  /// scale_sigma: standard deviation of the run's common relative scale
  /// error (0: none, the motions' errors alone).
  /// rotation_sigma: standard deviation (rad per metre, each axis) of the
  /// run's common rotation rate (0: none).
  explicit WorldCovarianceChain(double scale_sigma = 0.0, double rotation_sigma = 0.0)
      : scale_sigma_(scale_sigma), rotation_sigma_(rotation_sigma) {}

  /// The first frame: the world pose is exact (the world is its frame).
  void Reset() {
    independent_.setZero();
    scale_jacobian_.setZero();
    rotation_jacobian_.setZero();
  }

  /// Appends one motion T_prev_curr with its covariance. A non-finite
  /// covariance makes the world covariance NaN from here on (unknown, not
  /// small).
  void Append(const Eigen::Isometry3d& T_prev_curr, const Matrix6d& motion_covariance) {
    const Matrix6d motion = motion_covariance.allFinite()
                                ? motion_covariance
                                : Matrix6d::Constant(std::numeric_limits<double>::quiet_NaN());
    independent_ = ComposeCovariance(independent_, T_prev_curr, motion);
    const Matrix6d back = Adjoint(T_prev_curr.inverse());
    scale_jacobian_ = back * scale_jacobian_;
    scale_jacobian_.tail<3>() += T_prev_curr.linear().transpose() * T_prev_curr.translation();
    rotation_jacobian_ = back * rotation_jacobian_;
    rotation_jacobian_.topRows<3>() +=
        T_prev_curr.translation().norm() * Eigen::Matrix3d::Identity();
  }

  /// Of T_world_curr: the independent part plus the common scale and
  /// rotation-rate terms.
  Matrix6d covariance() const {
    return independent_ +
           scale_sigma_ * scale_sigma_ * scale_jacobian_ * scale_jacobian_.transpose() +
           rotation_sigma_ * rotation_sigma_ * rotation_jacobian_ * rotation_jacobian_.transpose();
  }
  /// The independent part alone (ComposeCovariance along the chain).
  const Matrix6d& independent() const { return independent_; }

 private:
  double scale_sigma_ = 0.0;
  double rotation_sigma_ = 0.0;
  Matrix6d independent_ = Matrix6d::Zero();
  Vector6d scale_jacobian_ = Vector6d::Zero();
  Eigen::Matrix<double, 6, 3> rotation_jacobian_ = Eigen::Matrix<double, 6, 3>::Zero();
};

}  // namespace vo
