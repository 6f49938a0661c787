// vo-test-libs: vo_core
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The world-pose covariance chain (vo/geometry/world_covariance.h): without
// the shared terms it is ComposeCovariance along the chain; with them, it
// covers a scale error or a rotation rate shared by every motion of a run,
// which the independent chain alone misses (Monte Carlo, known truth).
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

// Mean world NEES at the end of `runs` Monte Carlo runs of 150 steps: each
// run draws its shared error with `draw`, `bias(T, shared)` turns each true
// motion T into the biased estimate, and independent errors drawn from
// MotionCovariance() are added on top. `with`: against `prototype`'s
// covariance (its shared terms); `without`: against its independent part.
struct MeanNees {
  double with = 0.0, without = 0.0;
};

template <class Draw, class Bias>
MeanNees MonteCarloNees(const WorldCovarianceChain& prototype, unsigned seed, Draw draw,
                        Bias bias) {
  const int runs = 400, n = 150;
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  const Matrix6d L = MotionCovariance().llt().matrixL();
  MeanNees m;
  for (int r = 0; r < runs; ++r) {
    const auto shared = draw(rng);
    Eigen::Isometry3d gt = Eigen::Isometry3d::Identity(), est = gt;
    WorldCovarianceChain chain = prototype;
    chain.Reset();
    for (int i = 1; i < n; ++i) {
      const Eigen::Isometry3d T = Step(i);
      Vector6d z;
      for (int k = 0; k < 6; ++k) z[k] = N(rng);
      // T_true = T_est Exp(delta) -> T_est = T_true Exp(delta)^-1.
      const Eigen::Isometry3d T_est = ApplyRightPerturbation(bias(T, shared), -(L * z));
      gt = gt * T;
      est = est * T_est;
      chain.Append(T_est, MotionCovariance());
    }
    const Vector6d d = RightPerturbationError(est, gt);
    m.with += d.dot(chain.covariance().llt().solve(d)) / runs;
    m.without += d.dot(chain.independent().llt().solve(d)) / runs;
  }
  return m;
}

// Estimated translations all scaled by one (1 + s) per run, s ~ N(0, 0.002^2):
// the world pose's mean NEES is ~6 with the scale term and several times that
// without it.
TEST(WorldCovariance, CoversAScaleErrorSharedByTheWholeRun) {
  const double scale_sigma = 0.002;
  const MeanNees m = MonteCarloNees(
      WorldCovarianceChain(scale_sigma), 7,
      [&](std::mt19937& rng) { return scale_sigma * std::normal_distribution<double>()(rng); },
      [](const Eigen::Isometry3d& T, double s) {
        Eigen::Isometry3d T_est = T;
        T_est.translation() *= 1.0 + s;
        return T_est;
      });
  // Mean of 400 chi^2_6 draws: 6 +- 3.5 * sqrt(12 / 400) ~ [5.4, 6.6].
  EXPECT_NEAR(m.with, 6.0, 0.6);
  EXPECT_GT(m.without, 15.0);
}

// The same with one rotation rate per metre shared by the run (session 25):
// each estimated motion turned by Exp(|t| b), b ~ N(0, 1e-4^2 I) rad/m per
// run. With the rotation term the mean NEES is ~6, without it several times.
TEST(WorldCovariance, CoversARotationRateSharedByTheWholeRun) {
  const double rotation_sigma = 1e-4;
  const MeanNees m = MonteCarloNees(
      WorldCovarianceChain(0.0, rotation_sigma), 8,
      [&](std::mt19937& rng) {
        std::normal_distribution<double> N(0.0, rotation_sigma);
        return Eigen::Vector3d(N(rng), N(rng), N(rng));
      },
      [](const Eigen::Isometry3d& T, const Eigen::Vector3d& b) {
        Vector6d bias = Vector6d::Zero();
        bias.head<3>() = T.translation().norm() * b;
        return ApplyRightPerturbation(T, bias);
      });
  EXPECT_NEAR(m.with, 6.0, 0.6);
  EXPECT_GT(m.without, 15.0);
}

}  // namespace
}  // namespace vo
