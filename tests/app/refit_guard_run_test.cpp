// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The one runaway of the reject/refit loop seen (session 18, docs/robustness.md
// section 6): best on town_nuisance seed 3 rendered at supersample 2, frames
// 125-140 as `vo_run --simulate town --seed 3 --noise 4 --blur 3
// --gain-jitter 0.15 --supersample 2 --first 125 --last 140`. Piece frame 13
// (scenario frame 138, a 132 mm step) ran away to 155 mm of lateral error
// without pipeline.refit_guard; with best.yaml's guard it stays within 10 %
// of its step. Since session 22 best.yaml re-measures blurred matches with
// 19 px patches, with which this frame no longer runs away (1.9 % off without
// the guard); the test keeps session 18's 15 px patches, the conditions of
// the runaway, and changes nothing else of the preset.
// vo-test-cost: 20
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "support/presets.h"
#include "vo/app/run.h"
#include "vo/io/trajectory.h"

namespace {

// Piece frame 13's translation error over max(true step, 5 cm); -1 on a failed run.
double Frame13Error(const std::string& config, const std::string& out) {
  std::filesystem::remove_all(out);
  vo::RunOptions o;
  o.config = config;
  o.simulate = "town";
  o.seed = 3;
  o.noise = 4.0;
  o.blur = 3.0;
  o.gain_jitter = 0.15;
  o.supersample = 2;
  o.first = 125;
  o.last = 140;
  o.out = out;
  auto s = vo::RunSequence(o);
  EXPECT_TRUE(s.ok()) << s.status().message();
  if (!s.ok()) return -1.0;
  const auto est_or = vo::ReadKittiPoses(out + "/trajectory_kitti.txt");
  const auto gt_or = vo::ReadKittiPoses(out + "/ground_truth_kitti.txt");
  EXPECT_TRUE(est_or.ok() && gt_or.ok());
  if (!est_or.ok() || !gt_or.ok()) return -1.0;
  const std::vector<Eigen::Isometry3d>& est = *est_or;
  const std::vector<Eigen::Isometry3d>& gt = *gt_or;
  EXPECT_EQ(est.size(), 16u);
  EXPECT_EQ(gt.size(), 16u);
  if (est.size() < 14 || gt.size() < 14) return -1.0;
  const Eigen::Isometry3d me = est[12].inverse() * est[13], mg = gt[12].inverse() * gt[13];
  const double step = mg.translation().norm();
  EXPECT_GT(step, 0.1);  // the piece still holds the 132 mm step
  return (me.translation() - mg.translation()).norm() / std::max(step, 0.05);
}

TEST(RefitGuard, KeepsTheRunawayFrameWithinTenPercentOfItsStep) {
  const std::string dir = ::testing::TempDir() + "/vo_refit_guard";
  std::string yaml = vo::testing::PresetText("best");
  // The runaway's patches (header).
  ASSERT_TRUE(vo::testing::ReplaceFirst(&yaml, "subpixel_window: 19", "subpixel_window: 15"));
  ASSERT_TRUE(vo::testing::ReplaceFirst(&yaml, "refine_window: 19", "refine_window: 15"));
  // And the 3-D residual test of session 18: with residual_rigidity's
  // `space: image` (session 25, an option then) this frame does not run away
  // even without the guard (measured in session 26), so a preset using it
  // would no longer test the guard here. No-op while best.yaml judges in 3-D.
  vo::testing::ReplaceFirst(&yaml, "space: image", "space: \"3d\"");
  const std::string on_config = dir + "_best_on.yaml";
  std::ofstream(on_config) << yaml;
  const double with_guard = Frame13Error(on_config, dir + "_on");
  // The same with the guard off (the seeds' loop).
  ASSERT_TRUE(vo::testing::ReplaceFirst(&yaml, "refit_guard: 5", "refit_guard: 0"));
  const std::string off_config = dir + "_best_off.yaml";
  std::ofstream(off_config) << yaml;
  const double without = Frame13Error(off_config, dir + "_off");
  EXPECT_GE(with_guard, 0.0);
  EXPECT_LT(with_guard, 0.10) << "frame 13 is " << 100 * with_guard << " % of its step off";
  // The runaway this guards against is still there without it (if another
  // change removed it, this piece no longer tests the guard: find another).
  EXPECT_GT(without, 0.5) << "without the guard frame 13 is " << 100 * without << " % off";
}

}  // namespace
