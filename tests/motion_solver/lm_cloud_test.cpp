// vo-test-libs: vo_core vo_geometry_so3 vo_motion_solver_schonemann vo_motion_solver_lm_cloud
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/motion_solver/lm_cloud.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <string>

#include "vo/geometry/so3.h"
#include "support/offset_pair.h"
#include "support/solve_pair.h"
#include "vo/testing/motion_fixtures.h"

namespace vo {
namespace {

using testing::NoiseModel;
using testing::PixelNoise;

using testing::SolveWith;

TEST(LmCloud, EulerMatchesEquation320) {
  const double phi = 0.3, theta = -0.2, psi = 0.7;
  const double cf = std::cos(phi), sf = std::sin(phi), ct = std::cos(theta),
               st = std::sin(theta), cp = std::cos(psi), sp = std::sin(psi);
  Eigen::Matrix3d printed;  // the expanded product of eq. 3.20
  printed << ct * cp, sf * st * cp + cf * sp, -cf * st * cp + sf * sp,  //
      -ct * sp, -sf * st * sp + cf * cp, cf * st * sp + sf * cp,         //
      st, -sf * ct, cf * ct;
  const Eigen::Matrix3d R = EulerRotation(Eigen::Vector3d(phi, theta, psi));
  EXPECT_LT((R - printed).norm(), 1e-14);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  EXPECT_LT((EulerAngles(R) - Eigen::Vector3d(phi, theta, psi)).norm(), 1e-12);
}

TEST(LmCloud, RecoversExactMotionAllVariants) {
  const StereoCamera cam = testing::KittiLikeCamera();
  std::mt19937 rng(21);
  for (const char* r : {"3d", "reprojection", "symmetric_reprojection"}) {
    for (const char* w : {"none", "expected_error", "expected_error_ray"}) {
      LmCloudOptions o;
      o.residual = r;
      o.weighting = w;
      // A pixel residual may also carry the disparity offset (exact data: 0).
      o.estimate_disparity_offset = std::string(r) != "3d" && std::string(w) == "none";
      auto solver = MakeLmCloudSolver(o);
      ASSERT_TRUE(solver.ok());
      EXPECT_EQ((*solver)->name(), "lm_cloud");
      for (int trial = 0; trial < 10; ++trial) {
        const Eigen::Isometry3d T = testing::RandomMotion(0.2, 2.0, &rng);
        auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 50, 3, 30, &rng),
                                   NoiseModel(), &rng);
        MotionEstimate e = SolveWith(**solver, s, cam);
        ASSERT_TRUE(e.success) << r << "/" << w << ": " << e.failure_reason;
        EXPECT_LE(RightPerturbationError(e.T_prev_curr, T).norm(), 1e-9) << r << "/" << w;
      }
    }
  }
}

TEST(LmCloud, TranslationAndRotationModes) {
  const StereoCamera cam = testing::KittiLikeCamera();
  std::mt19937 rng(22);
  const auto pts = testing::RandomPointsInView(cam, 60, 3, 30, &rng);
  // Translation mode, rotation from the prior (gyro).
  Eigen::Isometry3d T = testing::RandomMotion(0.1, 1.5, &rng);
  auto s = testing::MakePair(cam, T, pts, NoiseModel(), &rng);
  LmCloudOptions o;
  o.mode = "translation";
  auto solver = MakeLmCloudSolver(o);
  MotionPrior prior;
  prior.valid = true;
  prior.rotation_only = true;
  prior.T_prev_curr.linear() = T.linear();
  prior.covariance = Matrix6d::Identity() * 1e-6;
  MotionEstimate e = SolveWith(**solver, s, cam, nullptr, &prior);
  ASSERT_TRUE(e.success) << e.failure_reason;
  EXPECT_LE(RightPerturbationError(e.T_prev_curr, T).norm(), 1e-9);
  // Without a prior the rotation is identity: pure translation is recovered,
  // the covariance of the fixed rotation is unknown.
  Eigen::Isometry3d Tt = Eigen::Isometry3d::Identity();
  Tt.translation() = Eigen::Vector3d(0.1, -0.05, 1.2);
  auto st = testing::MakePair(cam, Tt, pts, NoiseModel{PixelNoise::kGaussian, 0.5}, &rng);
  o.weighting = "expected_error";  // unweighted 3-D errors at 30 m are ~0.3 m
  solver = MakeLmCloudSolver(o);
  e = SolveWith(**solver, st, cam);
  ASSERT_TRUE(e.success) << e.failure_reason;
  EXPECT_LT((e.T_prev_curr.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_LT((e.T_prev_curr.translation() - Tt.translation()).norm(), 0.1);
  EXPECT_FALSE(e.covariance_valid);
  // Rotation mode: pure rotation.
  o.mode = "rotation";
  solver = MakeLmCloudSolver(o);
  Eigen::Isometry3d Tr = Eigen::Isometry3d::Identity();
  Tr.linear() = ExpSO3(Eigen::Vector3d(0.01, 0.05, -0.02));
  auto sr = testing::MakePair(cam, Tr, pts, NoiseModel(), &rng);
  e = SolveWith(**solver, sr, cam);
  ASSERT_TRUE(e.success) << e.failure_reason;
  EXPECT_LE(RightPerturbationError(e.T_prev_curr, Tr).norm(), 1e-9);
  EXPECT_LT(e.T_prev_curr.translation().norm(), 1e-15);
  // Regression: a rotation-only (gyro) prior with a huge placeholder
  // translation variance must neither fix the translation nor fail the frame
  // as "not observable" (it failed every EuRoC frame before).
  MotionPrior gyro;
  gyro.valid = true;
  gyro.rotation_only = true;
  gyro.T_prev_curr.linear() = Tr.linear();
  gyro.T_prev_curr.translation() = Eigen::Vector3d(5, 5, 5);
  gyro.covariance = Matrix6d::Identity() * 1e6;
  gyro.covariance.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * 1e-6;
  e = SolveWith(**solver, sr, cam, nullptr, &gyro);
  ASSERT_TRUE(e.success) << e.failure_reason;
  EXPECT_LE(RightPerturbationError(e.T_prev_curr, Tr).norm(), 1e-9);
  EXPECT_LT(e.T_prev_curr.translation().norm(), 1e-15);
}

TEST(LmCloud, BadInputFailsWithReason) {
  const StereoCamera cam = testing::KittiLikeCamera();
  for (const char* w : {"none", "expected_error", "expected_error_ray"}) {
    std::mt19937 rng(23);
    LmCloudOptions o;
    o.weighting = w;
    auto solver = MakeLmCloudSolver(o);
    ASSERT_TRUE(solver.ok());
    const std::string tag = std::string("lm_cloud ") + w;
    const Eigen::Isometry3d T = testing::RandomMotion(0.05, 1.0, &rng);
    auto check_fails = [&](const testing::SyntheticPair& s, const std::string& what) {
      testing::ExpectFailsWithReason(**solver, s, cam, tag, what);
    };
    for (const auto& c : testing::DegenerateMotionCases(cam, T, &rng)) check_fails(c.second, c.first);
    if (std::string(w) != "none") {  // the weighted fits read the pixel covariances
      auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 20, 5, 10, &rng),
                                 NoiseModel(), &rng);
      s.curr[2].left.covariance(0, 0) = std::numeric_limits<double>::quiet_NaN();
      check_fails(s, "NaN pixel covariance");
    }
  }
}

TEST(LmCloud, ReportsNees) {
  // The LM covariance is the classical s^2 (J^T J)^-1; report its NEES on the
  // KITTI-like fixture (not required to be calibrated; see docs/motion.md).
  const StereoCamera cam = testing::KittiLikeCamera();
  double rot_err_3d[3] = {0, 0, 0}, nees_3d[3] = {0, 0, 0};
  for (const char* r : {"3d", "reprojection", "symmetric_reprojection"}) {
    int wi = -1;
    for (const char* w : {"none", "expected_error", "expected_error_ray"}) {
      ++wi;
      LmCloudOptions o;
      o.residual = r;
      o.weighting = w;
      auto solver = MakeLmCloudSolver(o);
      std::mt19937 rng(24);
      double nees = 0, err = 0, rot = 0;
      const int frames = 200;
      for (int f = 0; f < frames; ++f) {
        const Eigen::Isometry3d T = testing::RandomMotion(0.1, 1.5, &rng);
        auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 100, 3, 30, &rng),
                                   NoiseModel{PixelNoise::kGaussian, 0.5}, &rng);
        MotionEstimate e = SolveWith(**solver, s, cam);
        ASSERT_TRUE(e.success) << e.failure_reason;
        ASSERT_TRUE(e.covariance_valid);
        const Vector6d d = RightPerturbationError(e.T_prev_curr, T);
        nees += d.dot(e.covariance.ldlt().solve(d));
        err += d.tail<3>().norm();
        rot += d.head<3>().norm();
      }
      std::cout << "[lm_cloud] residual=" << r << " weighting=" << w << " mean NEES over "
                << frames << " frames = " << nees / frames << ", mean translation error "
                << err / frames << " m, mean rotation error " << rot / frames << " rad\n";
      EXPECT_TRUE(std::isfinite(nees));
      if (std::string(r) == "3d") {
        rot_err_3d[wi] = rot / frames;
        nees_3d[wi] = nees / frames;
      }
      if (std::string(r) != "3d" && wi == 2) {
        // The effective-variance weighting knows the moved point's error; the
        // symmetric residual's two sides count one point's information once
        // (without that, the classical covariance would be half as large).
        EXPECT_GT(nees / frames, 3.0) << r;
        EXPECT_LT(nees / frames, 7.0) << r;
      }
    }
  }
  // The ray-aligned weighting models the stereo error's shape, so it is the
  // most accurate 3-D fit and its classical covariance is calibrated.
  EXPECT_LT(rot_err_3d[2], 0.7 * rot_err_3d[1]);
  EXPECT_GT(nees_3d[2], 4.5);
  EXPECT_LT(nees_3d[2], 8.0);
}

// estimate_disparity_offset (as ml's): a constant offset of every measured
// right column (measured disparity = true - delta, re-triangulated as a
// pipeline would) is recovered over a sequence and the motion is then more
// accurate; with exact calibration the estimate stays near 0.
TEST(LmCloud, EstimatesDisparityOffsetOverASequence) {
  const StereoCamera cam = testing::KittiLikeCamera();
  for (const char* r : {"reprojection", "symmetric_reprojection"}) {
    for (const double delta_true : {0.0, 0.3}) {
      LmCloudOptions o;
      o.residual = r;
      o.weighting = "expected_error_ray";
      o.estimate_disparity_offset = true;
      // The symmetric form runs with a 0.1 px deadband (ml.h): 0.3 px leaves it.
      o.disparity_offset_deadband = std::string(r) == "symmetric_reprojection" ? 0.1 : 0.0;
      auto with = MakeLmCloudSolver(o);
      o.estimate_disparity_offset = false;
      auto without = MakeLmCloudSolver(o);
      ASSERT_TRUE(with.ok() && without.ok());
      double err_with = 0.0, err_without = 0.0;
      std::string why;
      ASSERT_TRUE(testing::RunOffsetSequence(cam, delta_true, **with, **without, &err_with,
                                             &err_without, &why))
          << r << ": " << why;
      const LmCloudSolver& diag = **with;
      std::cout << "[lm_cloud] " << r << " delta true " << delta_true << " estimated "
                << diag.disparity_offset() << " +- " << diag.disparity_offset_sigma()
                << "; mean translation error " << err_with << " m vs " << err_without
                << " m without\n";
      EXPECT_NEAR(diag.disparity_offset(), delta_true, 0.06) << r;
      if (delta_true > 0.0) {
        EXPECT_LT(err_with, 0.7 * err_without) << r;
      }
      (*with)->Reset();
      EXPECT_EQ(diag.disparity_offset(), 0.0);
    }
  }
  LmCloudOptions bad;
  bad.estimate_disparity_offset = true;  // with the default "3d" residual
  EXPECT_FALSE(MakeLmCloudSolver(bad).ok());
}

// The residual space is declared (a multi-head fusion pipeline refuses pixel
// residuals): 3-D for the thesis' fit, image for both pixel residuals.
TEST(LmCloud, DeclaresItsResidualSpace) {
  for (const char* r : {"3d", "reprojection", "symmetric_reprojection"}) {
    LmCloudOptions o;
    o.residual = r;
    auto solver = MakeLmCloudSolver(o);
    ASSERT_TRUE(solver.ok()) << r;
    EXPECT_EQ((*solver)->residual_space(),
              std::string(r) == "3d" ? ResidualSpace::kPoints3d : ResidualSpace::kImage)
        << r;
  }
}

}  // namespace
}  // namespace vo
