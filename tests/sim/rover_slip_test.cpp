// vo-test-libs: vo_core vo_sim vo_io vo_camera vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Issue 15: the rover drive with a dead-reckoned platform prior.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "vo/geometry/so3.h"
#include "vo/io/platform_prior.h"
#include "vo/io/trajectory.h"
#include "vo/sim/simulate.h"
#include "vo/sim/trajectories.h"
#include "vo/sim/world.h"

namespace vo {
namespace sim {
namespace {
namespace fs = std::filesystem;

double Step(const Poses& p, int i) {
  return (p[static_cast<std::size_t>(i)].translation() - p[static_cast<std::size_t>(i - 1)].translation())
      .norm();
}

TEST(RoverSlip, StuckStretchSlipAndHeadingDrift) {
  for (std::uint64_t seed : {1u, 2u, 7u}) {
    const RoverSlipDrive d = RoverSlipTrajectory(300, seed);
    ASSERT_EQ(d.T_world_cam.size(), 300u);
    ASSERT_EQ(d.T_start_platform.size(), 300u);
    ASSERT_EQ(d.slip.size(), 300u);
    EXPECT_TRUE(d.T_start_platform.front().isApprox(Eigen::Isometry3d::Identity(), 1e-12));
    // 20 stuck frames after a third of the run: the camera stands still, the
    // wheels say 8 cm.
    ASSERT_GE(d.stuck_first, 100) << seed;
    EXPECT_EQ(d.stuck_last - d.stuck_first + 1, 20) << seed;
    for (int i = d.stuck_first; i <= d.stuck_last; ++i) {
      EXPECT_LT(Step(d.T_world_cam, i), 1e-12) << "seed " << seed << " frame " << i;
      EXPECT_NEAR(Step(d.T_start_platform, i), 0.08, 1e-9) << "seed " << seed << " frame " << i;
      EXPECT_EQ(d.slip[static_cast<std::size_t>(i)], 1.0);
    }
    // Driving frames: slip in [0.15, 0.40], the wheels' distance the truth's
    // divided by 1 - slip. The camera's step is not exactly the body's (0.3 m
    // lever under the bumps' pitch, the bounce): per frame within 20 %, over
    // the drive within 3 %; without the 1 / (1 - slip) both would be off by
    // a third.
    double slip_sum = 0, truth_sum = 0, unslipped_sum = 0;
    int driving = 0;
    for (int i = 1; i < 300; ++i) {
      const double s = d.slip[static_cast<std::size_t>(i)];
      if (s <= 0 || s >= 1) continue;
      EXPECT_GE(s, 0.15 - 1e-12);
      EXPECT_LE(s, 0.40 + 1e-12);
      const double truth = Step(d.T_world_cam, i), wheel = Step(d.T_start_platform, i);
      EXPECT_NEAR(wheel * (1 - s), truth, 0.2 * truth) << "seed " << seed << " frame " << i;
      truth_sum += truth;
      unslipped_sum += wheel * (1 - s);
      slip_sum += s;
      ++driving;
    }
    ASSERT_GT(driving, 150);
    EXPECT_NEAR(unslipped_sum / truth_sum, 1.0, 0.03) << seed;
    EXPECT_NEAR(slip_sum / driving, 0.275, 0.06) << seed;
    // Heading drift: the prior's final yaw differs from the truth's by
    // 0.01-0.02 deg per frame (up to a few tenths of noise).
    const Eigen::Isometry3d cam_prior = d.T_platform_cam.inverse() * d.T_start_platform.back() * d.T_platform_cam;
    const Eigen::Matrix3d R_err = d.T_world_cam.front().linear().transpose() *
                                  d.T_world_cam.back().linear() * cam_prior.linear().transpose();
    const double drift_deg = RotationAngle(R_err) * 180 / M_PI;
    EXPECT_GT(drift_deg, 0.01 * 299 - 0.5) << seed;
    EXPECT_LT(drift_deg, 0.02 * 299 + 0.5) << seed;
  }
}

TEST(RoverSlip, BeforeTheStuckStretchItIsTheRoverDrive) {
  const Poses rover = RoverTrajectory(300, 4);
  const RoverSlipDrive d = RoverSlipTrajectory(300, 4);
  for (int i = 0; i < d.stuck_first; ++i) {
    EXPECT_TRUE(d.T_world_cam[static_cast<std::size_t>(i)].isApprox(rover[static_cast<std::size_t>(i)], 1e-12))
        << i;
  }
  const RoverSlipDrive again = RoverSlipTrajectory(300, 4);
  for (int i = 0; i < 300; ++i) {
    EXPECT_EQ(d.T_start_platform[static_cast<std::size_t>(i)].matrix(),
              again.T_start_platform[static_cast<std::size_t>(i)].matrix());
  }
  EXPECT_TRUE(RoverSlipTrajectory(0, 1).T_world_cam.empty());
}

TEST(RoverSlip, ScenarioCarriesThePriorAndSimulateWritesIt) {
  auto sc = MakeScenario("rover_slip", 8, 2);
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  ASSERT_EQ(sc->platform_prior.size(), 8u);
  EXPECT_FALSE(sc->T_platform_cam.isApprox(Eigen::Isometry3d::Identity()));
  auto plain = MakeScenario("rover", 8, 2);
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(plain->platform_prior.empty());

  const fs::path dir = fs::temp_directory_path() / "vo_rover_slip_simulate_test";
  fs::remove_all(dir);
  SimulateOptions o;
  o.render.supersample = 1;
  o.drop_probability = 0.3;  // the prior is of the written frames
  auto n = WriteKittiScenario(*sc, dir.string(), o);
  ASSERT_TRUE(n.ok()) << n.status().message();
  auto prior = PlatformPrior::Open((dir / "prior.txt").string(), (dir / "prior_frame.txt").string());
  ASSERT_TRUE(prior.ok()) << prior.status().message();
  ASSERT_EQ(prior->size(), *n);
  EXPECT_TRUE(prior->T_platform_camera().isApprox(sc->T_platform_cam, 1e-6));
  const auto kept = KeptFrames(8, 0.3, o.seed);
  ASSERT_EQ(static_cast<int>(kept.size()), *n);
  for (int i = 1; i < *n; ++i) {
    const Eigen::Isometry3d want = sc->platform_prior[static_cast<std::size_t>(kept[static_cast<std::size_t>(i - 1)])].inverse() *
                                   sc->platform_prior[static_cast<std::size_t>(kept[static_cast<std::size_t>(i)])];
    auto m = prior->CameraMotion(i - 1, i);
    ASSERT_TRUE(m.ok());
    const Eigen::Isometry3d X = sc->T_platform_cam;
    EXPECT_LT((m->T_prev_curr.matrix() - (X.inverse() * want * X).matrix()).norm(), 1e-6) << i;
  }
  // A scenario without a prior writes no prior files.
  const fs::path dir2 = fs::temp_directory_path() / "vo_rover_plain_simulate_test";
  fs::remove_all(dir2);
  auto short_plain = MakeScenario("forward", 3, 1);
  ASSERT_TRUE(short_plain.ok());
  ASSERT_TRUE(WriteKittiScenario(*short_plain, dir2.string(), o).ok());
  EXPECT_FALSE(fs::exists(dir2 / "prior.txt"));
  fs::remove_all(dir);
  fs::remove_all(dir2);
}

}  // namespace
}  // namespace sim
}  // namespace vo
