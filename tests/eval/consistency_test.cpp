// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The covariance-honesty checks (vo/eval/consistency.h) on trajectories with
// errors drawn from known covariances, and the first-order world-covariance
// propagation (ComposeCovariance) against a Monte-Carlo chain.
#include "vo/eval/consistency.h"

#include <random>

#include <gtest/gtest.h>

#include "vo/geometry/so3.h"

namespace vo {
namespace eval {
namespace {

Matrix6d MotionCovariance() {
  Vector6d s;
  s << 0.002, 0.003, 0.001, 0.01, 0.004, 0.02;  // rad, m
  Matrix6d S = s.cwiseAbs2().asDiagonal();
  S(3, 5) = S(5, 3) = 0.5 * s[3] * s[5];  // a correlation
  return S;
}

Eigen::Isometry3d Step(int i) {
  Vector6d xi;
  xi << 0.01 * std::sin(0.1 * i), 0.03, 0.0, 0.1, 0.0, 1.0;
  return ApplyRightPerturbation(Eigen::Isometry3d::Identity(), xi);
}

// Ground truth and an estimate whose motions are off by draws from `drawn`.
void MakeRun(int n, const Matrix6d& drawn, std::uint32_t seed, std::vector<Eigen::Isometry3d>* gt,
             std::vector<Eigen::Isometry3d>* est) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  const Matrix6d L = drawn.llt().matrixL();
  gt->assign(1, Eigen::Isometry3d::Identity());
  est->assign(1, Eigen::Isometry3d::Identity());
  for (int i = 1; i < n; ++i) {
    Vector6d z;
    for (int k = 0; k < 6; ++k) z[k] = N(rng);
    const Eigen::Isometry3d T = Step(i);
    gt->push_back(gt->back() * T);
    // T_true = T_est Exp(delta) -> T_est = T_true Exp(delta)^-1.
    const Eigen::Isometry3d D = ApplyRightPerturbation(Eigen::Isometry3d::Identity(), L * z);
    est->push_back(est->back() * T * D.inverse());
  }
}

TEST(Consistency, CalibratedCovarianceIsInItsBand) {
  std::vector<Eigen::Isometry3d> gt, est;
  MakeRun(3000, MotionCovariance(), 7, &gt, &est);
  const std::vector<Matrix6d> cov(gt.size(), MotionCovariance());
  auto c = CheckCovariances(gt, est, cov, CovarianceOf::kMotion);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->frames, 2999);
  EXPECT_GE(c->mean_nees, c->lower95);
  EXPECT_LE(c->mean_nees, c->upper95);
  EXPECT_NEAR(c->mean_nees, 6.0, 0.3);
  for (int k = 0; k < 6; ++k) EXPECT_LT(c->beyond3_pct[k], 0.8) << k;  // expected 0.27 %
  EXPECT_EQ(c->any_axis_beyond5_pct, 0.0);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(c->axis_mean_z2[k], 1.0, 0.1) << k;
}

// A covariance of the wrong shape: x translation's sigma half the truth and
// rotation about y's twice it, the rest right. The mean NEES (4 + 0.25 + 4 x 1
// = 8.25) only says "somewhat overconfident"; the per-axis means say where: 4
// and 0.25.
TEST(Consistency, PerAxisMeansShowAWronglyShapedCovariance) {
  std::vector<Eigen::Isometry3d> gt, est;
  Matrix6d truth = MotionCovariance();
  truth(3, 5) = truth(5, 3) = 0.0;  // uncorrelated, so each axis stands alone
  MakeRun(3000, truth, 11, &gt, &est);
  Matrix6d reported = truth;
  reported(3, 3) /= 4.0;
  reported(1, 1) *= 4.0;
  auto c = CheckCovariances(gt, est, std::vector<Matrix6d>(gt.size(), reported),
                            CovarianceOf::kMotion);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_NEAR(c->axis_mean_z2[3], 4.0, 0.4);
  EXPECT_NEAR(c->axis_mean_z2[1], 0.25, 0.03);
  for (int k : {0, 2, 4, 5}) EXPECT_NEAR(c->axis_mean_z2[k], 1.0, 0.1) << k;
  EXPECT_NEAR(c->mean_nees, 6.0 + 2.25, 0.5);
}

TEST(Consistency, OverconfidentCovarianceIsCaught) {
  std::vector<Eigen::Isometry3d> gt, est;
  MakeRun(1000, MotionCovariance(), 8, &gt, &est);
  const std::vector<Matrix6d> cov(gt.size(), MotionCovariance() / 25.0);  // sigma 5x too small
  auto c = CheckCovariances(gt, est, cov, CovarianceOf::kMotion);
  ASSERT_TRUE(c.ok());
  EXPECT_GT(c->mean_nees, 100.0);
  EXPECT_GT(c->any_axis_beyond3_pct, 50.0);
  EXPECT_GT(c->any_axis_beyond5_pct, 20.0);
}

TEST(Consistency, MaskAndUnusableCovariancesAreSkipped) {
  std::vector<Eigen::Isometry3d> gt, est;
  MakeRun(20, MotionCovariance(), 9, &gt, &est);
  std::vector<Matrix6d> cov(gt.size(), MotionCovariance());
  cov[3].setConstant(std::nan(""));
  cov[4].setZero();
  std::vector<bool> use(gt.size(), true);
  use[5] = false;
  auto c = CheckCovariances(gt, est, cov, CovarianceOf::kMotion, use);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->frames, 16);  // 19 motions - 3
  EXPECT_EQ(c->skipped, 3);
  EXPECT_FALSE(CheckCovariances(gt, est, std::vector<Matrix6d>(3), CovarianceOf::kMotion).ok());
  EXPECT_FALSE(
      CheckCovariances(gt, est, std::vector<Matrix6d>(gt.size(), Matrix6d::Zero()),
                       CovarianceOf::kMotion)
          .ok());
}

// The propagated world covariance covers the world error of a chain whose
// motion errors are drawn from the motion covariance.
TEST(Consistency, WorldCovariancePropagationMatchesMonteCarlo) {
  const int n = 60, runs = 400;
  const Matrix6d S = MotionCovariance();
  std::vector<Matrix6d> world(n);
  {
    std::vector<Eigen::Isometry3d> gt, est;
    MakeRun(n, S, 1, &gt, &est);
    world[0].setZero();
    for (int i = 1; i < n; ++i) {
      // The estimate's motion is what the propagation sees (first order).
      world[static_cast<std::size_t>(i)] =
          ComposeCovariance(world[static_cast<std::size_t>(i - 1)], Step(i), S);
    }
  }
  double nees_sum = 0.0;
  for (int r = 0; r < runs; ++r) {
    std::vector<Eigen::Isometry3d> gt, est;
    MakeRun(n, S, 100 + static_cast<std::uint32_t>(r), &gt, &est);
    const Vector6d d = RightPerturbationError(est.back(), gt.back());
    nees_sum += d.dot(world.back().llt().solve(d));
  }
  // Mean NEES of 400 draws: 6 +- 3.5 * sqrt(12 / 400) ~ [5.4, 6.6].
  EXPECT_NEAR(nees_sum / runs, 6.0, 0.6);
}

// Window lines whose relative poses T_reference_curr are off the truth by
// draws from their covariance are in the band; 5x too small a covariance is
// caught; a row outside the ground truth is an error that names it.
TEST(Consistency, WindowCovariancesOfRelativePoses) {
  std::vector<Eigen::Isometry3d> gt, unused;
  MakeRun(3001, MotionCovariance(), 3, &gt, &unused);
  std::mt19937 rng(11);
  std::normal_distribution<double> N(0.0, 1.0);
  const Matrix6d S = 4.0 * MotionCovariance();
  const Matrix6d L = S.llt().matrixL();
  WindowCovarianceFile w, tight;
  for (std::int64_t i = 10; i < 3001; ++i) {
    Vector6d z;
    for (int k = 0; k < 6; ++k) z[k] = N(rng);
    const std::int64_t j = i - 9;
    const Eigen::Isometry3d truth = gt[static_cast<std::size_t>(j)].inverse() *
                                    gt[static_cast<std::size_t>(i)];
    // T_true = T_est Exp(delta) -> T_est = T_true Exp(delta)^-1.
    const Eigen::Isometry3d est =
        truth * ApplyRightPerturbation(Eigen::Isometry3d::Identity(), L * z).inverse();
    for (WindowCovarianceFile* f : {&w, &tight}) {
      f->row.push_back(i);
      f->reference_row.push_back(j);
      f->T_reference_curr.push_back(est);
    }
    w.covariance.push_back(S);
    tight.covariance.push_back(S / 25.0);
  }
  auto c = CheckWindowCovariances(gt, w);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->frames, 2991);
  EXPECT_GE(c->mean_nees, c->lower95);
  EXPECT_LE(c->mean_nees, c->upper95);
  auto t = CheckWindowCovariances(gt, tight);
  ASSERT_TRUE(t.ok());
  EXPECT_GT(t->mean_nees, 100.0);
  w.row.back() = 3001;
  auto bad = CheckWindowCovariances(gt, w);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("row 3001"), std::string::npos) << bad.status().message();
}

TEST(Consistency, JsonHasTheKeys) {
  std::vector<Eigen::Isometry3d> gt, est;
  MakeRun(250, MotionCovariance(), 3, &gt, &est);
  std::vector<Matrix6d> world(gt.size(), MotionCovariance() * 10.0);
  auto c = CheckCovariances(gt, est, world, CovarianceOf::kWorld);
  ASSERT_TRUE(c.ok());
  const std::string j = ConsistencyToJson(*c, true);
  for (const char* key : {"\"mean_nees\"", "\"beyond_3sigma_pct\"", "\"beyond_5sigma_pct\"",
                          "\"any_axis_beyond_5sigma_pct\"", "\"axis_mean_z2\": [",
                          "\"nees_at_frames\": {\"100\":",
                          "\"200\":"}) {
    EXPECT_NE(j.find(key), std::string::npos) << key << " in " << j;
  }
}

}  // namespace
}  // namespace eval
}  // namespace vo
