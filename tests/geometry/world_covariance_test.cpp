// vo-test-libs: vo_core
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The world-pose covariance chain (vo/geometry/world_covariance.h): without
// the scale term it is ComposeCovariance along the chain; with it, it covers
// a scale error shared by every motion of a run, which the independent chain
// alone misses (Monte Carlo, known truth).
#include "vo/geometry/world_covariance.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace vo {
namespace {

Eigen::Isometry3d Step(int i) {
  Vector6d xi;
  xi << 0.01 * std::sin(0.1 * i), 0.03 * std::cos(0.05 * i), 0.0, 0.1, 0.0, 1.0;
  return ApplyRightPerturbation(Eigen::Isometry3d::Identity(), xi);
}

Matrix6d MotionCovariance() {
  Vector6d s;
  s << 2e-4, 3e-4, 1e-4, 3e-3, 2e-3, 4e-3;  // rad, m
  return s.cwiseAbs2().asDiagonal();
}

TEST(WorldCovariance, WithoutScaleErrorItIsTheComposedChain) {
  WorldCovarianceChain chain;
  Matrix6d expect = Matrix6d::Zero();
  for (int i = 1; i < 50; ++i) {
    chain.Append(Step(i), MotionCovariance() * (1.0 + 0.1 * i));
    expect = ComposeCovariance(expect, Step(i), MotionCovariance() * (1.0 + 0.1 * i));
  }
  EXPECT_EQ(chain.covariance(), expect);
  EXPECT_EQ(chain.independent(), expect);
  chain.Reset();
  EXPECT_EQ(chain.covariance(), Matrix6d::Zero());
}

TEST(WorldCovariance, ANonFiniteMotionMakesTheWorldUnknown) {
  WorldCovarianceChain chain(0.001);
  chain.Append(Step(1), MotionCovariance());
  Matrix6d bad = MotionCovariance();
  bad(0, 0) = std::nan("");
  chain.Append(Step(2), bad);
  chain.Append(Step(3), MotionCovariance());
  EXPECT_FALSE(chain.covariance().allFinite());
}

// Runs of 150 one-metre steps whose estimated translations are all scaled by
// one (1 + s), s ~ N(0, 0.002^2) drawn per run, on top of independent motion
// errors drawn from MotionCovariance(): the world pose's mean NEES is ~6 with
// the scale term and several times that without it.
TEST(WorldCovariance, CoversAScaleErrorSharedByTheWholeRun) {
  const double scale_sigma = 0.002;
  const int runs = 400, n = 150;
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0.0, 1.0);
  const Matrix6d L = MotionCovariance().llt().matrixL();
  double with = 0.0, without = 0.0;
  for (int r = 0; r < runs; ++r) {
    const double s = scale_sigma * N(rng);
    Eigen::Isometry3d gt = Eigen::Isometry3d::Identity(), est = gt;
    WorldCovarianceChain chain(scale_sigma);
    for (int i = 1; i < n; ++i) {
      const Eigen::Isometry3d T = Step(i);
      Eigen::Isometry3d T_est = T;
      T_est.translation() *= 1.0 + s;
      Vector6d z;
      for (int k = 0; k < 6; ++k) z[k] = N(rng);
      // T_true = T_est Exp(delta) -> T_est = T_true Exp(delta)^-1.
      T_est = ApplyRightPerturbation(T_est, -(L * z));
      gt = gt * T;
      est = est * T_est;
      chain.Append(T_est, MotionCovariance());
    }
    const Vector6d d = RightPerturbationError(est, gt);
    with += d.dot(chain.covariance().llt().solve(d));
    without += d.dot(chain.independent().llt().solve(d));
  }
  // Mean of 400 chi^2_6 draws: 6 +- 3.5 * sqrt(12 / 400) ~ [5.4, 6.6].
  EXPECT_NEAR(with / runs, 6.0, 0.6);
  EXPECT_GT(without / runs, 15.0);
}

}  // namespace
}  // namespace vo
