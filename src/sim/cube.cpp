// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/sim/cube.h"

#include <cmath>

#include "sim/rng.h"
#include "vo/sim/trajectories.h"

namespace vo {
namespace sim {

StereoFeature MakeStereoFeature(const StereoCamera& cam, const Eigen::Vector2d& left,
                                const Eigen::Vector2d& right, double sigma_px) {
  StereoFeature f;
  f.left.uv = left;
  f.right.uv = right;
  const double var = sigma_px * sigma_px;
  f.left.covariance = f.right.covariance = Eigen::Matrix2d::Identity() * var;
  if (!cam.Triangulate(left, right, &f.p_cam)) {
    f.covariance = Eigen::Matrix3d::Identity() * 1e6;
    return f;
  }
  // Triangulate: Z = fx b / d, d = uL - uR; X = (uL - cx) Z / fx;
  // Y = ((vL + vR) / 2 - cy) Z / fy. Jacobian w.r.t. (uL, vL, uR, vR).
  const double d = left.x() - right.x();
  const double Z = f.p_cam.z();
  const double dZ_duL = -Z / d, dZ_duR = Z / d;
  const double xn = (left.x() - cam.cx) / cam.fx;
  const double yn = (0.5 * (left.y() + right.y()) - cam.cy) / cam.fy;
  Eigen::Matrix<double, 3, 4> J;
  J << Z / cam.fx + xn * dZ_duL, 0, xn * dZ_duR, 0,  //
      yn * dZ_duL, 0.5 * Z / cam.fy, yn * dZ_duR, 0.5 * Z / cam.fy,  //
      dZ_duL, 0, dZ_duR, 0;
  f.covariance = var * J * J.transpose();
  return f;
}

StatusOr<CubeExperiment> MakeCubeExperiment(const StereoCamera& camera, const CubeOptions& options,
                                            const std::vector<Eigen::Isometry3d>& trajectory) {
  VO_RETURN_IF_ERROR(options.Validate().WithContext("CubeOptions"));
  VO_RETURN_IF_ERROR(camera.Validate());
  CubeExperiment ex;
  ex.camera = camera;
  ex.T_world_cam = trajectory.empty() ? Johansson6Trajectory() : trajectory;
  if (ex.T_world_cam.size() < 2) return InvalidArgumentError("cube experiment needs >= 2 poses");
  std::vector<Eigen::Vector3d> cube;  // in front of the camera, centre (0, 0, distance)
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k)
        cube.emplace_back(i * options.spacing_m, j * options.spacing_m,
                          options.distance_m + k * options.spacing_m);
  const double a = options.noise_px;
  const double sigma = options.covariance_sigma_px > 0 ? options.covariance_sigma_px
                       : a > 0                          ? a / std::sqrt(3.0)
                                                        : 0.05;
  internal::Rng rng(options.seed);
  auto noise = [&] { return a > 0 ? Eigen::Vector2d(rng.Uniform(-a, a), rng.Uniform(-a, a))
                                  : Eigen::Vector2d(0, 0); };
  auto observe = [&](const Eigen::Vector3d& p_cam, int id, StereoFeature* out) {
    if (p_cam.z() < 0.1) return false;
    const Eigen::Vector2d l = camera.ProjectLeft(p_cam) + noise();
    const Eigen::Vector2d r = camera.ProjectRight(p_cam) + noise();
    auto inside = [&](const Eigen::Vector2d& x) {
      return x.x() >= -0.5 && x.y() >= -0.5 && x.x() <= camera.width - 0.5 &&
             x.y() <= camera.height - 0.5;
    };
    if (!inside(l) || !inside(r)) return false;
    *out = MakeStereoFeature(camera, l, r, sigma);
    out->track_id = id;
    out->left.track_id = out->right.track_id = id;
    return true;
  };
  for (std::size_t f = 0; f + 1 < ex.T_world_cam.size(); ++f) {
    CubeFramePair pair;
    pair.T_prev_curr = ex.T_world_cam[f].inverse() * ex.T_world_cam[f + 1];
    const Eigen::Isometry3d T_curr_prev = pair.T_prev_curr.inverse();
    for (std::size_t k = 0; k < cube.size(); ++k) {
      StereoFeature fp, fc;
      const int id = static_cast<int>(k);
      if (observe(cube[k], id, &fp) && observe(T_curr_prev * cube[k], id, &fc)) {
        pair.prev.push_back(fp);
        pair.curr.push_back(fc);
      }
    }
    ex.pairs.push_back(std::move(pair));
  }
  const Eigen::Isometry3d T_world_cam0 = ex.T_world_cam[0];
  for (const auto& T : ex.T_world_cam) {
    std::vector<StereoFeature> seen;
    const Eigen::Isometry3d T_cam_cam0 = T.inverse() * T_world_cam0;
    for (std::size_t k = 0; k < cube.size(); ++k) {
      StereoFeature f;
      if (observe(T_cam_cam0 * cube[k], static_cast<int>(k), &f)) seen.push_back(f);
    }
    ex.frames.push_back(std::move(seen));
  }
  return ex;
}

}  // namespace sim
}  // namespace vo
