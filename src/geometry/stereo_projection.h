// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The rectified stereo projection (camera.h) as one 4-vector (uL, vL, uR, vR)
// and its 4x3 Jacobian with respect to the point in the left camera frame:
// the one home of this formula for the solvers and the back end.
#pragma once

#include <Eigen/Core>

#include "vo/camera.h"

namespace vo {
namespace internal {

/// (uL, vL, uR, vR) of a point in the left camera frame, z > 0.
inline Eigen::Vector4d StereoProject(const StereoCamera& c, const Eigen::Vector3d& X) {
  const double iz = 1.0 / X.z();
  return Eigen::Vector4d(c.fx * X.x() * iz + c.cx, c.fy * X.y() * iz + c.cy,
                         c.fx * (X.x() - c.baseline) * iz + c.cx, c.fy * X.y() * iz + c.cy);
}

/// d StereoProject / d X.
inline Eigen::Matrix<double, 4, 3> StereoProjectJacobian(const StereoCamera& c,
                                                         const Eigen::Vector3d& X) {
  const double iz = 1.0 / X.z(), iz2 = iz * iz;
  Eigen::Matrix<double, 4, 3> J;
  J << c.fx * iz, 0, -c.fx * X.x() * iz2,  //
      0, c.fy * iz, -c.fy * X.y() * iz2,   //
      c.fx * iz, 0, -c.fx * (X.x() - c.baseline) * iz2,  //
      0, c.fy * iz, -c.fy * X.y() * iz2;
  return J;
}

}  // namespace internal
}  // namespace vo
