// vo-test-libs: vo_objects
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The zero-translation decision (src/pipeline/stationary_test.h): on
// independent pixel noise its statistic follows chi^2_3 when the camera only
// rotates, a few centimetres of translation are far beyond any gate, and it
// never decides on too few points.
#include "pipeline/stationary_test.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "support/cameras.h"
#include "support/stereo_pair.h"
#include "vo/geometry/so3.h"

namespace vo {
namespace internal {
namespace {

constexpr double kChi2_3_99 = 11.34;  // chi^2_3 at 0.99

using Pair = testing::StereoPair;
using testing::MakeStereoPair;

Eigen::Isometry3d Motion(const Eigen::Vector3d& rot_deg, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ExpSO3(rot_deg * M_PI / 180.0);
  T.translation() = t;
  return T;
}

StationaryVerdict Decide(const Pair& p, const Eigen::Isometry3d& fitted, double gate) {
  return TestStationary(p.P, p.Q, p.inlier, p.P.size(), testing::Kitti06Camera(), fitted, gate);
}

TEST(ZeroTranslation, StatisticFollowsChiSquare3WhenTheCameraOnlyRotates) {
  const Eigen::Isometry3d truth = Motion({0.2, 0.05, 0.0}, Eigen::Vector3d::Zero());
  // The fit a solver hands over is off by noise: start the test from there.
  const Eigen::Isometry3d fitted = Motion({0.21, 0.04, 0.01}, {0.004, -0.002, 0.01});
  double sum = 0.0;
  int above = 0;
  const int trials = 200;
  for (int k = 0; k < trials; ++k) {
    const StationaryVerdict v = Decide(MakeStereoPair(truth, 0.3, 150, 100 + k), fitted, kChi2_3_99);
    ASSERT_EQ(v.used, 150);
    sum += v.lambda;
    above += v.lambda > kChi2_3_99;
  }
  // chi^2_3: mean 3 (the mean of 200 has a spread of 0.17), 1 % above 11.34.
  EXPECT_NEAR(sum / trials, 3.0, 0.6);
  EXPECT_LE(above, 8);
}

TEST(ZeroTranslation, RotationOnlyIsStationaryWithTheRotationRecovered) {
  const Eigen::Isometry3d truth = Motion({0.2, -0.1, 0.05}, Eigen::Vector3d::Zero());
  const Eigen::Isometry3d fitted = Motion({0.22, -0.12, 0.05}, {0.01, 0.0, -0.02});
  const StationaryVerdict v = Decide(MakeStereoPair(truth, 0.3, 150, 7), fitted, kChi2_3_99);
  EXPECT_TRUE(v.stationary) << v.lambda;
  EXPECT_LT(RotationAngle(v.R_prev_curr.transpose() * truth.linear()) * 180.0 / M_PI, 0.01);
}

TEST(ZeroTranslation, CentimetresOfTranslationAreNotStationary) {
  for (const Eigen::Vector3d& t : {Eigen::Vector3d(0, 0, 0.03), Eigen::Vector3d(0.01, 0, 0),
                                   Eigen::Vector3d(0, 0.01, 0)}) {
    const Eigen::Isometry3d truth = Motion({0.0, 0.3, 0.0}, t);
    const StationaryVerdict v = Decide(MakeStereoPair(truth, 0.3, 150, 11), truth, 40.0);
    EXPECT_FALSE(v.stationary) << t.transpose();
    EXPECT_GT(v.lambda, 200.0) << t.transpose();
  }
}

TEST(ZeroTranslation, NeverDecidesOnTooFewPoints) {
  Pair p = MakeStereoPair(Eigen::Isometry3d::Identity(), 0.3, 10, 3);
  std::fill(p.inlier.begin(), p.inlier.end(), 0);
  p.inlier[0] = p.inlier[1] = p.inlier[2] = 1;
  StationaryVerdict v = Decide(p, Eigen::Isometry3d::Identity(), 1e9);
  EXPECT_FALSE(v.stationary);
  EXPECT_EQ(v.used, 3);
  // A point behind the camera or a non-finite one does not count.
  p.inlier[3] = p.inlier[4] = 1;
  p.P[3].p_cam.z() = -5.0;
  p.Q[4].left.uv.x() = NAN;
  v = Decide(p, Eigen::Isometry3d::Identity(), 1e9);
  EXPECT_FALSE(v.stationary);
  EXPECT_EQ(v.used, 3);
  // Only the first `count` entries are read (one head of a fused problem).
  std::fill(p.inlier.begin(), p.inlier.end(), 1);
  v = TestStationary(p.P, p.Q, p.inlier, 2, testing::Kitti06Camera(), Eigen::Isometry3d::Identity(),
                     1e9);
  EXPECT_EQ(v.used, 2);
  EXPECT_FALSE(v.stationary);
}

}  // namespace
}  // namespace internal
}  // namespace vo
