// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Where a previous feature is expected in the current left image, and how
// uncertain that is (Doc 6.5 p.20-21): shared by the trackers.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vo/camera.h"
#include "vo/geometry/so3.h"
#include "vo/types.h"

namespace vo {

/// Pixel covariance (px^2) of the left projection of p_curr = T_curr_prev *
/// s.p_cam, from the point's own covariance and the prediction's 6x6
/// covariance S6 (types.h right perturbation):
///   Sigma_uv = J_proj (R Sigma_p R^T + J_delta S6 J_delta^T) J_proj^T,
///   J_delta = d p_curr / d delta = [ [p_curr]x  -I ].
/// p_curr.z() must be > 0.
inline Eigen::Matrix2d PredictedPixelCovariance(const StereoFeature& s,
                                                const Eigen::Vector3d& p_curr,
                                                const Eigen::Isometry3d& T_curr_prev,
                                                const Matrix6d& S6, const StereoCamera& cam) {
  Eigen::Matrix<double, 2, 3> Jp;
  const double iz = 1.0 / p_curr.z();
  Jp << cam.fx * iz, 0.0, -cam.fx * p_curr.x() * iz * iz, 0.0, cam.fy * iz,
      -cam.fy * p_curr.y() * iz * iz;
  Eigen::Matrix<double, 3, 6> Jd;
  Jd.leftCols<3>() = Skew(p_curr);
  Jd.rightCols<3>() = -Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d R = T_curr_prev.linear();
  const Eigen::Matrix3d S3 = R * s.covariance * R.transpose() + Jd * S6 * Jd.transpose();
  return Jp * S3 * Jp.transpose();
}

}  // namespace vo
