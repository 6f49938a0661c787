// vo-test-libs: vo_core vo_geometry_so3 vo_motion_solver_schonemann vo_motion_solver_ml vo_motion_solver_lm_cloud
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Johansson's experiment 6 (thesis 4.8): a 3x3x3 cube of points 25 cm apart,
// 2 m in front of his indoor stereo camera (f = 1000 px, b = 60 mm), trajectory
// 20 x 1 cm forward, 45 x 1 deg yaw, twice, then 20 x 1 cm sideways; poses
// accumulated by eq. 3.22 (T_world_curr = T_world_prev T_prev_curr).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <memory>
#include <random>

#include "vo/geometry/so3.h"
#include "vo/motion_solver/lm_cloud.h"
#include "vo/motion_solver/ml.h"
#include "vo/motion_solver/schonemann.h"
#include "vo/testing/motion_fixtures.h"

namespace vo {
namespace {

using testing::NoiseModel;
using testing::PixelNoise;

struct RunResult {
  bool ok = true;
  Eigen::Isometry3d T_world_end = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_true = Eigen::Isometry3d::Identity();
  double travelled = 0.0;
};

RunResult RunSequence(MotionSolver& solver, const NoiseModel& noise, std::mt19937* rng) {
  const StereoCamera cam = testing::JohanssonCamera();
  const auto cube = testing::JohanssonCube();
  RunResult res;
  for (const Eigen::Isometry3d& step : testing::JohanssonTrajectory()) {
    // The cube is always 2 m in front of the current camera; its previous
    // position follows from the motion (thesis 4.8.1).
    auto s = testing::MakePair(cam, step, cube, noise, rng);
    if (s.prev.size() != cube.size()) {
      res.ok = false;
      return res;
    }
    MotionProblem p;
    p.prev = &s.prev;
    p.curr = &s.curr;
    p.inlier = &s.inlier;
    p.camera = &cam;
    MotionEstimate e;
    if (!solver.Solve(p, &e).ok() || !e.success) {
      ADD_FAILURE() << e.failure_reason;
      res.ok = false;
      return res;
    }
    res.T_world_end = res.T_world_end * e.T_prev_curr;  // eq. 3.22
    res.T_world_true = res.T_world_true * step;
    res.travelled += step.translation().norm();
  }
  return res;
}

struct Named {
  std::string name;
  std::function<std::unique_ptr<MotionSolver>()> make;
};

std::vector<Named> Solvers() {
  std::vector<Named> v;
  v.push_back({"lm_cloud unweighted", [] {
                 return std::move(MakeLmCloudSolver(LmCloudOptions()).value());
               }});
  v.push_back({"lm_cloud expected_error", [] {
                 LmCloudOptions o;
                 o.weighting = "expected_error";
                 return std::move(MakeLmCloudSolver(o).value());
               }});
  v.push_back({"lm_cloud reprojection", [] {
                 LmCloudOptions o;
                 o.residual = "reprojection";
                 o.weighting = "expected_error";
                 return std::move(MakeLmCloudSolver(o).value());
               }});
  v.push_back({"ml 3d", [] { return std::move(MakeMlSolver(MlOptions()).value()); }});
  v.push_back({"ml reprojection", [] {
                 MlOptions o;
                 o.residual = "reprojection";
                 return std::move(MakeMlSolver(o).value());
               }});
  v.push_back({"schonemann covariance", [] {
                 return std::move(MakeSchonemannSolver(SchonemannOptions()).value());
               }});
  return v;
}

TEST(Cube, NoiseFreeWholeSequenceError) {
  for (const Named& n : Solvers()) {
    auto solver = n.make();
    std::mt19937 rng(31);
    RunResult r = RunSequence(*solver, NoiseModel(), &rng);
    ASSERT_TRUE(r.ok) << n.name;
    const double err = (r.T_world_end.translation() - r.T_world_true.translation()).norm();
    const double rot = RotationAngle(r.T_world_end.linear().transpose() * r.T_world_true.linear());
    std::cout << "[cube] noise-free " << n.name << ": endpoint error " << err * 1e3
              << " mm, rotation error " << rot << " rad, travelled " << r.travelled << " m\n";
    EXPECT_LE(err, 0.2e-3) << n.name;
  }
}

TEST(Cube, UniformHalfPixelNoiseEndpointError) {
  // Endpoint error as % of the travelled distance (thesis eq. 4.1 uses per-axis
  // errors; we report the norm and the mean of the per-axis values), averaged
  // over 20 noise realisations. Johansson reports ~15% (y, z) for one run.
  const int runs = 20;
  for (const Named& n : Solvers()) {
    double sum_norm = 0, sum_axis = 0;
    int ok_runs = 0;
    for (int k = 0; k < runs; ++k) {
      auto solver = n.make();
      std::mt19937 rng(100 + k);
      RunResult r = RunSequence(*solver, NoiseModel{PixelNoise::kUniform, 0.5}, &rng);
      if (!r.ok) continue;
      ++ok_runs;
      const Eigen::Vector3d d = r.T_world_end.translation() - r.T_world_true.translation();
      sum_norm += d.norm() / r.travelled;
      sum_axis += d.cwiseAbs().mean() / r.travelled;
    }
    ASSERT_EQ(ok_runs, runs) << n.name;
    std::cout << "[cube] +-0.5 px uniform noise " << n.name << ": mean endpoint error "
              << 100 * sum_norm / runs << " % of travelled (norm), " << 100 * sum_axis / runs
              << " % (mean per-axis, eq. 4.1) over " << runs << " runs\n";
    RecordProperty(n.name, std::to_string(100 * sum_norm / runs));
    EXPECT_LT(sum_norm / runs, 2.0) << n.name;  // sanity: not lost entirely
  }
}

}  // namespace
}  // namespace vo
