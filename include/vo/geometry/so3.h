// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Small rotation/pose utilities shared by the solvers (header-only).
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vo/types.h"

namespace vo {

/// [w]x, the cross-product matrix.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

/// Rodrigues: rotation vector (rad) → rotation matrix.
inline Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  if (theta < 1e-12) return Eigen::Matrix3d::Identity() + Skew(w);
  return Eigen::AngleAxisd(theta, w / theta).toRotationMatrix();
}

/// Rotation matrix → rotation vector (rad), |result| in [0, pi].
inline Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

/// Rotation angle of R in radians.
inline double RotationAngle(const Eigen::Matrix3d& R) {
  const double c = std::max(-1.0, std::min(1.0, 0.5 * (R.trace() - 1.0)));
  return std::acos(c);
}

/// Pose perturbation (types.h convention): T * Exp(delta), delta = [dtheta; dt].
inline Eigen::Isometry3d ApplyRightPerturbation(const Eigen::Isometry3d& T,
                                                const Vector6d& delta) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() = ExpSO3(delta.head<3>());
  D.translation() = delta.tail<3>();
  return T * D;
}

/// The error delta with T_est * Exp(delta) ≈ T_true (first order), for NEES.
inline Vector6d RightPerturbationError(const Eigen::Isometry3d& T_est,
                                       const Eigen::Isometry3d& T_true) {
  const Eigen::Isometry3d D = T_est.inverse() * T_true;
  Vector6d d;
  d.head<3>() = LogSO3(D.linear());
  d.tail<3>() = D.translation();
  return d;
}

/// Adjoint of X = (R, t) for the [rotation; translation] ordering of types.h:
/// X Exp(xi) X^-1 = Exp(Ad_X xi). Maps a perturbation (and, as A S A^T, a
/// covariance) from frame b to frame a for X = T_a_b.
inline Matrix6d Adjoint(const Eigen::Isometry3d& X) {
  Matrix6d A = Matrix6d::Zero();
  A.topLeftCorner<3, 3>() = X.linear();
  A.bottomRightCorner<3, 3>() = X.linear();
  A.bottomLeftCorner<3, 3>() = Skew(X.translation()) * X.linear();
  return A;
}

/// First-order covariance of T_world_curr = T_world_prev * T_prev_curr
/// (types.h convention, right perturbations, the two errors independent):
/// T_world_prev Exp(e) T_prev_curr Exp(d) = T_world_curr Exp(Ad(T_prev_curr^-1) e + d),
/// so Sigma_curr = A Sigma_prev A^T + Sigma_motion with A = Ad(T_prev_curr^-1).
inline Matrix6d ComposeCovariance(const Matrix6d& world_prev, const Eigen::Isometry3d& T_prev_curr,
                                  const Matrix6d& motion) {
  const Matrix6d A = Adjoint(T_prev_curr.inverse());
  return A * world_prev * A.transpose() + motion;
}

/// Re-orthonormalises a nearly orthonormal matrix (SVD projection, det = +1).
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M);

}  // namespace vo
