// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "pipeline/observation_shift.h"

namespace vo {
namespace internal {

void ShiftObservation(const Eigen::Vector2d& o, const StereoCamera& camera, StereoFeature* q) {
  q->left.uv += o;
  q->right.uv += o;
  const double z = q->p_cam.z();
  q->p_cam.x() += o.x() * z / camera.fx;
  q->p_cam.y() += o.y() * z / camera.fy;
}

bool ShiftRightObservation(const Eigen::Vector2d& dr, StereoFeature* q) {
  const double d = q->left.uv.x() - q->right.uv.x();
  const double d_new = d - dr.x();
  if (!(d > 0.0) || !(d_new > 0.0)) return false;
  const double s = d / d_new;
  q->right.uv += dr;
  q->p_cam *= s;
  q->covariance *= s * s * s * s;
  return true;
}

void AddCommonShiftCovariance(const Eigen::Matrix2d& S, const StereoCamera& camera,
                              StereoFeature* q) {
  const double z = q->p_cam.z();
  if (!S.allFinite() || !(z > 0.0)) return;
  Eigen::Matrix<double, 3, 2> J = Eigen::Matrix<double, 3, 2>::Zero();
  J(0, 0) = z / camera.fx;
  J(1, 1) = z / camera.fy;
  q->covariance += J * S * J.transpose();
  q->left.covariance += S;
  q->right.covariance += S;
}

}  // namespace internal
}  // namespace vo
