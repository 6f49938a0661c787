// vo-test-libs: vo_core vo_geometry_so3 vo_motion_solver_schonemann
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/motion_solver/schonemann.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>

#include "vo/geometry/so3.h"
#include "support/solve_pair.h"
#include "vo/testing/motion_fixtures.h"

namespace vo {
namespace {

using testing::NoiseModel;
using testing::PixelNoise;

using testing::SolveWith;

TEST(Schonemann, RejectsBadOptions) {
  SchonemannOptions o;
  o.weighting = "nonsense";
  EXPECT_FALSE(MakeSchonemannSolver(o).ok());
  o = SchonemannOptions();
  o.min_points = 2;
  EXPECT_FALSE(MakeSchonemannSolver(o).ok());
}

TEST(Schonemann, RecoversExactMotionAllWeightings) {
  const StereoCamera cam = testing::KittiLikeCamera();
  std::mt19937 rng(1);
  for (const char* w : {"covariance", "yang", "uniform"}) {
    SchonemannOptions o;
    o.weighting = w;
    auto solver = MakeSchonemannSolver(o);
    ASSERT_TRUE(solver.ok());
    EXPECT_EQ((*solver)->name(), "schonemann");
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Isometry3d T = testing::RandomMotion(0.2, 2.0, &rng);
      auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 50, 3, 30, &rng),
                                 NoiseModel(), &rng);
      ASSERT_GE(s.prev.size(), 10u);
      MotionEstimate e = SolveWith(**solver, s, cam);
      ASSERT_TRUE(e.success) << e.failure_reason;
      const Vector6d d = RightPerturbationError(e.T_prev_curr, T);
      EXPECT_LE(d.norm(), 1e-9) << w;
      EXPECT_TRUE(e.covariance_valid);
      EXPECT_EQ(e.num_inliers, static_cast<int>(s.prev.size()));
    }
  }
}

TEST(Schonemann, ProperRotationForPlanarPoints) {
  // Coplanar points: E has rank 2 and the unfixed SVD solution can be a
  // reflection; the det fix must give the true rotation.
  const StereoCamera cam = testing::KittiLikeCamera();
  std::mt19937 rng(2);
  std::vector<Eigen::Vector3d> pts;
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 30; ++i) pts.emplace_back(u(rng), u(rng) * 0.35, 6.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ExpSO3(Eigen::Vector3d(0.02, 0.1, -0.03));
  T.translation() = Eigen::Vector3d(0.1, 0, 0.8);
  auto s = testing::MakePair(cam, T, pts, NoiseModel(), &rng);
  auto solver = MakeSchonemannSolver();
  ASSERT_EQ(s.prev.size(), pts.size());
  MotionEstimate e = SolveWith(**solver, s, cam);
  ASSERT_TRUE(e.success) << e.failure_reason;
  EXPECT_NEAR(e.T_prev_curr.linear().determinant(), 1.0, 1e-12);
  EXPECT_LE(RightPerturbationError(e.T_prev_curr, T).norm(), 1e-9);
}

TEST(Schonemann, BadInputFailsWithReason) {
  const StereoCamera cam = testing::KittiLikeCamera();
  std::mt19937 rng(3);
  auto solver = MakeSchonemannSolver();
  const Eigen::Isometry3d T = testing::RandomMotion(0.05, 1.0, &rng);
  auto check_fails = [&](const testing::SyntheticPair& s, const std::string& what) {
    testing::ExpectFailsWithReason(**solver, s, cam, "schonemann", what);
  };
  for (const auto& c : testing::DegenerateMotionCases(cam, T, &rng)) check_fails(c.second, c.first);
  {  // all masked out
    auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 20, 5, 10, &rng),
                               NoiseModel(), &rng);
    std::fill(s.inlier.begin(), s.inlier.end(), 0);
    s.inlier[0] = s.inlier[1] = 1;
    check_fails(s, "2 inliers of 20");
  }
  {  // coincident
    std::vector<Eigen::Vector3d> same(10, Eigen::Vector3d(0.3, 0.2, 9.0));
    auto s = testing::MakePair(cam, T, same, NoiseModel(), &rng);
    check_fails(s, "coincident");
  }
  {  // NaN covariance
    auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 20, 5, 10, &rng),
                               NoiseModel(), &rng);
    s.curr[4].covariance(1, 1) = std::numeric_limits<double>::quiet_NaN();
    check_fails(s, "NaN covariance");
  }
  {  // inf point
    auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 20, 5, 10, &rng),
                               NoiseModel(), &rng);
    s.prev[7].p_cam.x() = std::numeric_limits<double>::infinity();
    check_fails(s, "inf point");
  }
  {  // a NaN point that is masked out is ignored
    auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 20, 5, 10, &rng),
                               NoiseModel(), &rng);
    s.prev[7].p_cam.x() = std::numeric_limits<double>::quiet_NaN();
    s.inlier[7] = 0;
    MotionEstimate e = SolveWith(**solver, s, cam);
    EXPECT_TRUE(e.success) << e.failure_reason;
    EXPECT_EQ(e.num_inliers, static_cast<int>(s.prev.size()) - 1);
  }
}

TEST(Schonemann, InconsistentSizesAreAnError) {
  const StereoCamera cam = testing::KittiLikeCamera();
  std::vector<StereoFeature> a(5), b(4);
  std::vector<std::uint8_t> in(5, 1);
  MotionProblem p;
  p.prev = &a;
  p.curr = &b;
  p.inlier = &in;
  p.camera = &cam;
  MotionEstimate e;
  auto solver = MakeSchonemannSolver();
  EXPECT_FALSE((*solver)->Solve(p, &e).ok());
}

TEST(Schonemann, NoisyAccuracyAndNees) {
  // Reports the closed-form NEES (its covariance is Sigma_M at the closed-form
  // solution, an approximation). Checked only loosely.
  const StereoCamera cam = testing::KittiLikeCamera();
  std::mt19937 rng(4);
  for (const char* w : {"covariance", "yang", "uniform"}) {
    SchonemannOptions o;
    o.weighting = w;
    auto solver = MakeSchonemannSolver(o);
    double nees = 0;
    int n = 0;
    for (int f = 0; f < 200; ++f) {
      const Eigen::Isometry3d T = testing::RandomMotion(0.1, 1.5, &rng);
      auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 100, 3, 30, &rng),
                                 NoiseModel{PixelNoise::kGaussian, 0.5}, &rng);
      MotionEstimate e = SolveWith(**solver, s, cam);
      ASSERT_TRUE(e.success) << e.failure_reason;
      const Vector6d d = RightPerturbationError(e.T_prev_curr, T);
      nees += d.dot(e.covariance.ldlt().solve(d));
      ++n;
    }
    nees /= n;
    std::cout << "[schonemann] weighting=" << w << " mean NEES over " << n
              << " frames = " << nees << " (ideal 6)\n";
    RecordProperty(std::string("mean_nees_") + w, std::to_string(nees));
    EXPECT_GT(nees, 3.0);
    EXPECT_LT(nees, 200.0);
  }
}

}  // namespace
}  // namespace vo
