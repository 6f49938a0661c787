// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Synthetic stereo correspondences for motion-solver and 3-D rejector tests
// (header-only, test support; not part of the library ABI).
//
// A true point is projected into the left and right rectified images
// (camera.h), pixel noise is added independently to uL, vL, uR, vR, the noisy
// pixels are triangulated with StereoCamera::Triangulate and the 3x3
// covariance is propagated from the 2x2 pixel covariances through the
// Jacobian of that triangulation evaluated at the NOISY pixels, exactly what a
// real front end can do.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vo/camera.h"
#include "vo/geometry/so3.h"
#include "vo/types.h"

namespace vo {
namespace testing {

/// KITTI-like rectified stereo: fx 718.856, baseline 0.54 m, 1241x376.
inline StereoCamera KittiLikeCamera() {
  StereoCamera c;
  c.fx = c.fy = 718.856;
  c.cx = 607.1928;
  c.cy = 185.2157;
  c.baseline = 0.54;
  c.width = 1241;
  c.height = 376;
  return c;
}

/// Johansson's indoor stereo (thesis 2.5/3.2): Firefly MV 752x480, 6 mm lenses
/// with 6 um pixels (f = 1000 px), baseline 60 mm.
inline StereoCamera JohanssonCamera() {
  StereoCamera c;
  c.fx = c.fy = 1000.0;
  c.cx = 375.5;
  c.cy = 239.5;
  c.baseline = 0.06;
  c.width = 752;
  c.height = 480;
  return c;
}

enum class PixelNoise { kNone, kGaussian, kUniform };

struct NoiseModel {
  PixelNoise type = PixelNoise::kNone;
  /// Gaussian: standard deviation (px). Uniform: half width (px), noise in
  /// [-a, a], variance a^2 / 3.
  double magnitude = 0.0;
  double Variance() const {
    switch (type) {
      case PixelNoise::kGaussian: return magnitude * magnitude;
      case PixelNoise::kUniform: return magnitude * magnitude / 3.0;
      default: return 0.0;
    }
  }
};

/// d(X, Y, Z) / d(uL, vL, uR, vR) of StereoCamera::Triangulate
/// (Z = fx b / d, d = uL - uR, X = (uL - cx) Z / fx, Y = ((vL + vR)/2 - cy) Z / fy).
inline Eigen::Matrix<double, 3, 4> TriangulationJacobian(const StereoCamera& c,
                                                         const Eigen::Vector2d& l,
                                                         const Eigen::Vector2d& r) {
  const double d = l.x() - r.x();
  const double z = c.fx * c.baseline / d;
  const double dz_dd = -z / d;  // dZ/dd
  const double x = l.x() - c.cx, y = 0.5 * (l.y() + r.y()) - c.cy;
  Eigen::Matrix<double, 3, 4> J = Eigen::Matrix<double, 3, 4>::Zero();
  // columns: uL, vL, uR, vR; d(d)/duL = 1, d(d)/duR = -1.
  J(2, 0) = dz_dd;
  J(2, 2) = -dz_dd;
  J(0, 0) = z / c.fx + x / c.fx * dz_dd;
  J(0, 2) = -x / c.fx * dz_dd;
  J(1, 0) = y / c.fy * dz_dd;
  J(1, 2) = -y / c.fy * dz_dd;
  J(1, 1) = 0.5 * z / c.fy;
  J(1, 3) = 0.5 * z / c.fy;
  return J;
}

inline bool InImage(const StereoCamera& c, const Eigen::Vector2d& uv) {
  return uv.x() >= 0.0 && uv.y() >= 0.0 && uv.x() <= c.width - 1.0 && uv.y() <= c.height - 1.0;
}

/// Observes `p_true` (camera frame) with noise; false when it is not in front
/// of the camera, not inside both images or has no positive disparity.
inline bool Observe(const StereoCamera& c, const Eigen::Vector3d& p_true, const NoiseModel& noise,
                    std::mt19937* rng, StereoFeature* f, bool require_in_image = true) {
  if (!(p_true.z() > 0.1)) return false;
  Eigen::Vector2d l = c.ProjectLeft(p_true), r = c.ProjectRight(p_true);
  if (require_in_image && (!InImage(c, l) || !InImage(c, r))) return false;
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unif(-1.0, 1.0);
  auto draw = [&]() {
    switch (noise.type) {
      case PixelNoise::kGaussian: return noise.magnitude * gauss(*rng);
      case PixelNoise::kUniform: return noise.magnitude * unif(*rng);
      default: return 0.0;
    }
  };
  l += Eigen::Vector2d(draw(), draw());
  r += Eigen::Vector2d(draw(), draw());
  Eigen::Vector3d p;
  if (!c.Triangulate(l, r, &p)) return false;
  // A zero-noise model still needs a usable (positive definite) covariance:
  // use a nominal 0.5 px sigma for the propagation.
  const double var = noise.type == PixelNoise::kNone ? 0.25 : noise.Variance();
  f->left.uv = l;
  f->right.uv = r;
  f->left.covariance = Eigen::Matrix2d::Identity() * var;
  f->right.covariance = Eigen::Matrix2d::Identity() * var;
  f->p_cam = p;
  const Eigen::Matrix<double, 3, 4> J = TriangulationJacobian(c, l, r);
  f->covariance = var * J * J.transpose();
  return true;
}

/// Uniform random points in the view frustum of the left camera, depth in
/// [zmin, zmax] metres.
inline std::vector<Eigen::Vector3d> RandomPointsInView(const StereoCamera& c, int n, double zmin,
                                                       double zmax, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, c.width - 1.0), v(0.0, c.height - 1.0),
      z(zmin, zmax);
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(n);
  for (int i = 0; i < n; ++i) {
    const double zz = z(*rng);
    pts.emplace_back((u(*rng) - c.cx) * zz / c.fx, (v(*rng) - c.cy) * zz / c.fy, zz);
  }
  return pts;
}

/// A random small motion: rotation angle up to max_angle (rad) about a random
/// axis, translation up to max_translation (m) mostly forward.
inline Eigen::Isometry3d RandomMotion(double max_angle, double max_translation, std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Vector3d axis(g(*rng), g(*rng), g(*rng));
  axis.normalize();
  Eigen::Vector3d t(0.2 * g(*rng), 0.1 * g(*rng), 1.0);
  t = t.normalized() * max_translation * u(*rng);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ExpSO3(axis * max_angle * u(*rng));
  T.translation() = t;
  return T;
}

/// One synthetic frame pair: parallel prev/curr features (all inliers).
struct SyntheticPair {
  std::vector<StereoFeature> prev, curr;
  std::vector<std::uint8_t> inlier;
  std::vector<Eigen::Vector3d> true_curr;  ///< noise-free current-frame points
  Eigen::Isometry3d T_prev_curr = Eigen::Isometry3d::Identity();
};

/// Observes the current-frame points `points_curr` in the current frame and
/// T_prev_curr * points_curr in the previous frame, independent noise in each;
/// points not visible in both frames are dropped.
inline SyntheticPair MakePair(const StereoCamera& c, const Eigen::Isometry3d& T_prev_curr,
                              const std::vector<Eigen::Vector3d>& points_curr,
                              const NoiseModel& noise, std::mt19937* rng,
                              bool require_in_image = true) {
  SyntheticPair s;
  s.T_prev_curr = T_prev_curr;
  for (const Eigen::Vector3d& pc : points_curr) {
    StereoFeature fp, fc;
    if (!Observe(c, T_prev_curr * pc, noise, rng, &fp, require_in_image)) continue;
    if (!Observe(c, pc, noise, rng, &fc, require_in_image)) continue;
    fp.track_id = fc.track_id = static_cast<std::int64_t>(s.prev.size());
    s.prev.push_back(fp);
    s.curr.push_back(fc);
    s.true_curr.push_back(pc);
  }
  s.inlier.assign(s.prev.size(), 1);
  return s;
}

/// Johansson's experiment-6 cube (thesis 4.8.1): 3x3x3 points 0.25 m apart,
/// centred 2 m in front of the camera.
inline std::vector<Eigen::Vector3d> JohanssonCube() {
  std::vector<Eigen::Vector3d> pts;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) pts.emplace_back(0.25 * i, 0.25 * j, 2.0 + 0.25 * k);
  return pts;
}

/// Johansson's experiment-6 trajectory as per-frame T_prev_curr (150 steps):
/// 20 x 1 cm forward (+z), 45 x 1 deg yaw (about y), repeated, then 20 x 1 cm
/// sideways to the right (+x).
inline std::vector<Eigen::Isometry3d> JohanssonTrajectory() {
  std::vector<Eigen::Isometry3d> steps;
  Eigen::Isometry3d fwd = Eigen::Isometry3d::Identity();
  fwd.translation() = Eigen::Vector3d(0, 0, 0.01);
  Eigen::Isometry3d yaw = Eigen::Isometry3d::Identity();
  yaw.linear() = ExpSO3(Eigen::Vector3d(0, M_PI / 180.0, 0));
  Eigen::Isometry3d side = Eigen::Isometry3d::Identity();
  side.translation() = Eigen::Vector3d(0.01, 0, 0);
  for (int rep = 0; rep < 2; ++rep) {
    for (int i = 0; i < 20; ++i) steps.push_back(fwd);
    for (int i = 0; i < 45; ++i) steps.push_back(yaw);
  }
  for (int i = 0; i < 20; ++i) steps.push_back(side);
  return steps;
}

/// Wilson-Hilferty approximation of the chi-square quantile with k dof at the
/// standard normal quantile z.
inline double ChiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

/// Replaces each current feature of `s`, with probability `fraction`, by an
/// observation (0.5 px Gaussian noise) of an unrelated random point at least
/// 2 m from the true one: gross mismatches for outlier-rejection tests.
/// Returns the outlier flags.
inline std::vector<bool> InjectGrossOutliers(SyntheticPair* s, const StereoCamera& cam,
                                             double fraction, std::mt19937* rng) {
  std::vector<bool> out(s->prev.size(), false);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t i = 0; i < s->prev.size(); ++i) {
    if (u(*rng) >= fraction) continue;
    StereoFeature f;
    while (true) {
      const Eigen::Vector3d p = RandomPointsInView(cam, 1, 3, 30, rng)[0];
      if ((p - s->true_curr[i]).norm() < 2.0) continue;  // make it gross
      if (Observe(cam, p, NoiseModel{PixelNoise::kGaussian, 0.5}, rng, &f)) break;
    }
    s->curr[i] = f;
    out[i] = true;
  }
  return out;
}

/// Point sets every motion solver must refuse with a failure reason (never a
/// silent or confident wrong motion), named: "2 points", "collinear", "1 km"
/// (all points ~1 km away, 0.5 px noise, 1 m forward: translation
/// unobservable), "NaN covariance", "NaN point". `T` is the motion of the
/// well-conditioned ones.
inline std::vector<std::pair<std::string, SyntheticPair>> DegenerateMotionCases(
    const StereoCamera& cam, const Eigen::Isometry3d& T, std::mt19937* rng) {
  std::vector<std::pair<std::string, SyntheticPair>> cases;
  cases.emplace_back("2 points", MakePair(cam, T, RandomPointsInView(cam, 2, 5, 10, rng),
                                          NoiseModel(), rng));
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(-1.0 + 0.2 * i, 0.5, 8.0 + 0.5 * i);
  cases.emplace_back("collinear", MakePair(cam, T, line, NoiseModel(), rng));
  Eigen::Isometry3d forward = Eigen::Isometry3d::Identity();
  forward.translation() = Eigen::Vector3d(0, 0, 1);
  cases.emplace_back("1 km", MakePair(cam, forward, RandomPointsInView(cam, 100, 990, 1010, rng),
                                      NoiseModel{PixelNoise::kGaussian, 0.5}, rng,
                                      /*require_in_image=*/false));
  SyntheticPair nan_cov = MakePair(cam, T, RandomPointsInView(cam, 20, 5, 10, rng), NoiseModel(), rng);
  nan_cov.curr[2].covariance(2, 2) = std::numeric_limits<double>::quiet_NaN();
  cases.emplace_back("NaN covariance", nan_cov);
  SyntheticPair nan_point = MakePair(cam, T, RandomPointsInView(cam, 20, 5, 10, rng), NoiseModel(), rng);
  nan_point.curr[2].p_cam.y() = std::numeric_limits<double>::quiet_NaN();
  cases.emplace_back("NaN point", nan_point);
  return cases;
}

}  // namespace testing
}  // namespace vo
