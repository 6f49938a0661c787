// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// One frame of the disparity-offset sequences (ml and lm_cloud
// estimate_disparity_offset tests): ~1 m forward, 150 points at 4-40 m, 0.3 px
// Gaussian pixel noise, every measured right column shifted by delta_true
// (measured disparity = true - delta) and re-triangulated as a pipeline would.
#pragma once

#include <random>
#include <string>

#include <Eigen/Geometry>

#include "support/solve_pair.h"
#include "vo/testing/motion_fixtures.h"

namespace vo {
namespace testing {

/// *T receives the true motion; false if a shifted point cannot be triangulated.
inline bool MakeOffsetPair(const StereoCamera& cam, double delta_true, std::mt19937* rng,
                           Eigen::Isometry3d* T, SyntheticPair* pair) {
  *T = RandomMotion(0.02, 0.2, rng);
  T->translation().z() += 1.0;  // driving forward ~1 m per frame
  NoiseModel noise;
  noise.type = PixelNoise::kGaussian;
  noise.magnitude = 0.3;
  *pair = MakePair(cam, *T, RandomPointsInView(cam, 150, 4, 40, rng), noise, rng);
  for (auto* list : {&pair->prev, &pair->curr}) {
    for (StereoFeature& ft : *list) {
      ft.right.uv.x() += delta_true;
      if (!cam.Triangulate(ft.left.uv, ft.right.uv, &ft.p_cam)) return false;
      const Eigen::Matrix<double, 3, 4> J = TriangulationJacobian(cam, ft.left.uv, ft.right.uv);
      ft.covariance = noise.Variance() * J * J.transpose();
    }
  }
  return true;
}

/// 60 such frames (rng seeded 5) solved by `with` (estimating the offset) and
/// `without`; *err_* = their mean translation error (m) over the last 30.
/// false with *why when a pair cannot be made or a solve fails.
inline bool RunOffsetSequence(const StereoCamera& cam, double delta_true, MotionSolver& with,
                              MotionSolver& without, double* err_with, double* err_without,
                              std::string* why) {
  std::mt19937 rng(5);
  const int frames = 60;
  *err_with = *err_without = 0.0;
  for (int f = 0; f < frames; ++f) {
    Eigen::Isometry3d T;
    SyntheticPair s;
    if (!MakeOffsetPair(cam, delta_true, &rng, &T, &s)) {
      *why = "a shifted point cannot be triangulated";
      return false;
    }
    const MotionEstimate a = SolveWith(with, s, cam);
    const MotionEstimate b = SolveWith(without, s, cam);
    if (!a.success || !b.success) {
      *why = a.success ? b.failure_reason : a.failure_reason;
      return false;
    }
    if (f >= frames / 2) {
      *err_with += (a.T_prev_curr.translation() - T.translation()).norm() / (frames / 2);
      *err_without += (b.T_prev_curr.translation() - T.translation()).norm() / (frames / 2);
    }
  }
  return true;
}

}  // namespace testing
}  // namespace vo
