// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Two frames of stereo correspondences with known motion, for the
// zero-translation decision's test and benchmark (src/pipeline/stationary_test.h).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "geometry/stereo_projection.h"
#include "cameras.h"
#include "vo/types.h"

namespace vo {
namespace testing {

struct StereoPair {
  std::vector<StereoFeature> P, Q;
  std::vector<std::uint8_t> inlier;
};

/// n points 4-40 m ahead of the KITTI-06 camera; Q sees them after
/// T_prev_curr, with sigma px noise on each image coordinate.
inline StereoPair MakeStereoPair(const Eigen::Isometry3d& T_prev_curr, double sigma, int n,
                                 std::uint32_t seed) {
  const StereoCamera cam = Kitti06Camera();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-0.45, 0.45), uy(-0.2, 0.2), uz(4.0, 40.0);
  std::normal_distribution<double> noise(0.0, sigma);
  const Eigen::Isometry3d T_curr_prev = T_prev_curr.inverse();
  StereoPair p;
  for (int i = 0; i < n; ++i) {
    const double z = uz(rng);
    StereoFeature a, b;
    a.p_cam = Eigen::Vector3d(ux(rng) * z * 1.6, uy(rng) * z * 0.5, z);
    const Eigen::Vector4d q = internal::StereoProject(cam, T_curr_prev * a.p_cam);
    b.left.uv = Eigen::Vector2d(q[0] + noise(rng), q[1] + noise(rng));
    b.right.uv = Eigen::Vector2d(q[2] + noise(rng), q[3] + noise(rng));
    p.P.push_back(a);
    p.Q.push_back(b);
    p.inlier.push_back(1);
  }
  return p;
}

}  // namespace testing
}  // namespace vo
