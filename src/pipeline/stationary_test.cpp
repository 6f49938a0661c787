// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "pipeline/stationary_test.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "geometry/stereo_projection.h"
#include "vo/geometry/so3.h"

namespace vo {
namespace internal {
namespace {

struct Observation {
  Eigen::Vector3d X;  ///< previous 3-D point
  Eigen::Vector4d q;  ///< current (uL, vL, uR, vR)
};

// Sum of squared image residuals of T_curr_prev over the observations; +inf
// when a point falls behind the camera.
double Cost(const std::vector<Observation>& obs, const StereoCamera& c,
            const Eigen::Isometry3d& T_curr_prev) {
  double sum = 0.0;
  for (const Observation& o : obs) {
    const Eigen::Vector3d Xc = T_curr_prev * o.X;
    if (!(Xc.z() > 1e-6)) return HUGE_VAL;
    sum += (o.q - StereoProject(c, Xc)).squaredNorm();
  }
  return sum;
}

// Gauss-Newton on the image residuals from T_curr_prev: the rotation only
// (dof 3, the translation stays as it is) or the whole motion (dof 6), with
// the update X_c <- Exp(w) X_c + v. Returns the lowest cost reached.
double Minimise(const std::vector<Observation>& obs, const StereoCamera& c, int dof,
                Eigen::Isometry3d* T_curr_prev) {
  double cost = Cost(obs, c, *T_curr_prev);
  for (int it = 0; it < 8 && std::isfinite(cost); ++it) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    for (const Observation& o : obs) {
      const Eigen::Vector3d Xc = *T_curr_prev * o.X;
      Eigen::Matrix<double, 3, 6> A;
      A.leftCols<3>() = -Skew(Xc);
      A.rightCols<3>().setIdentity();
      const Eigen::Matrix<double, 4, 6> B = StereoProjectJacobian(c, Xc) * A;
      const Eigen::Vector4d r = o.q - StereoProject(c, Xc);
      H += B.transpose() * B;
      g += B.transpose() * r;
    }
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    if (dof == 3) {
      d.head<3>() = H.topLeftCorner<3, 3>().ldlt().solve(g.head<3>());
    } else {
      d = H.ldlt().solve(g);
    }
    if (!d.allFinite()) break;
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.linear() = ExpSO3(d.head<3>());
    step.translation() = d.tail<3>();
    const Eigen::Isometry3d next = step * *T_curr_prev;
    const double next_cost = Cost(obs, c, next);
    if (!(next_cost < cost)) break;
    const bool small = cost - next_cost < 1e-9 * cost;
    *T_curr_prev = next;
    cost = next_cost;
    if (small) break;
  }
  return cost;
}

}  // namespace

StationaryVerdict TestStationary(const std::vector<StereoFeature>& P,
                                 const std::vector<StereoFeature>& Q,
                                 const std::vector<std::uint8_t>& inlier, std::size_t count,
                                 const StereoCamera& camera, const Eigen::Isometry3d& T_prev_curr,
                                 double gate) {
  StationaryVerdict v;
  const std::size_t n = std::min({count, P.size(), Q.size(), inlier.size()});
  std::vector<Observation> obs;
  obs.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!inlier[i]) continue;
    Observation o;
    o.X = P[i].p_cam;
    o.q << Q[i].left.uv.x(), Q[i].left.uv.y(), Q[i].right.uv.x(), Q[i].right.uv.y();
    if (!(o.X.allFinite() && o.q.allFinite() && o.X.z() > 1e-6)) continue;
    obs.push_back(o);
  }
  v.used = static_cast<int>(obs.size());
  if (v.used < 4) return v;
  // Both models fitted to the same residuals from the fitted motion: the
  // full motion (C1), and its rotation about the camera centre alone (C0).
  Eigen::Isometry3d T1 = T_prev_curr.inverse();
  Eigen::Isometry3d T0 = T1;
  T0.translation().setZero();
  const double c1 = Minimise(obs, camera, 6, &T1);
  const double c0 = Minimise(obs, camera, 3, &T0);
  if (!(c1 > 0.0) || !std::isfinite(c0)) return v;
  const double s2 = c1 / (4.0 * v.used - 6.0);
  v.lambda = (c0 - c1) / s2;
  v.stationary = v.lambda <= gate;
  if (v.stationary) v.R_prev_curr = T0.linear().transpose();
  return v;
}

}  // namespace internal
}  // namespace vo
