// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/app/run.h"

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace {

std::string Preset() { return std::string(VO_SOURCE_DIR) + "/configs/best.yaml"; }

vo::RunOptions SyntheticDrive(int frames) {
  vo::RunOptions o;
  o.config = Preset();
  o.simulate = "drive";
  o.frames = frames;
  return o;
}

TEST(RunOptions, ValidateNamesTheField) {
  vo::RunOptions o = SyntheticDrive(6);
  o.step = 0;
  EXPECT_NE(o.Validate().message().find("RunOptions::step"), std::string::npos) << o.Validate().message();
  o = SyntheticDrive(6);
  o.kitti = "/somewhere";
  EXPECT_NE(o.Validate().message().find("only one of"), std::string::npos);
  o = SyntheticDrive(6);
  o.config.clear();
  EXPECT_FALSE(o.Validate().ok());
}

TEST(RunSequence, WithoutOutputFolderReturnsTrajectoryAndEvaluation) {
  auto s = vo::RunSequence(SyntheticDrive(6));
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->frames, 6);
  EXPECT_EQ(s->failed, 0);
  EXPECT_EQ(s->unusable, 0);
  EXPECT_FALSE(s->stopped);
  ASSERT_EQ(s->T_world_cam.size(), 6u);
  EXPECT_TRUE(s->T_world_cam.front().isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_TRUE(s->evaluated);
  EXPECT_NE(s->eval_json.find("\"motion_nees_mean\""), std::string::npos);
  EXPECT_GT(s->mean_ms, 0.0);
}

TEST(RunSequence, WritesTheOutputFilesAndReportsProgress) {
  const std::string out = ::testing::TempDir() + "/vo_run_test_out";
  std::filesystem::remove_all(out);
  vo::RunOptions o = SyntheticDrive(5);
  o.out = out;
  int calls = 0;
  vo::RunCallbacks cb;
  cb.progress = [&](const vo::RunProgress& p) {
    ++calls;
    EXPECT_EQ(p.frame, calls);
    EXPECT_EQ(p.frames, 5);
  };
  auto s = vo::RunSequence(o, cb);
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(calls, 5);
  for (const char* f : {"config.yaml", "trajectory_kitti.txt", "trajectory_tum.txt", "stats.csv",
                        "eval.json", "ground_truth_kitti.txt"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
  std::filesystem::remove_all(out);
}

TEST(RunSequence, BadInputIsAnErrorBeforeAnyFrame) {
  vo::RunOptions o = SyntheticDrive(5);
  o.config = "/nonexistent/preset.yaml";
  auto s = vo::RunSequence(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("preset.yaml"), std::string::npos);
  o = SyntheticDrive(5);
  o.simulate = "no_such_world";
  EXPECT_FALSE(vo::RunSequence(o).ok());
  o = SyntheticDrive(5);
  o.simulate.clear();
  o.kitti = "/nonexistent/kitti";
  s = vo::RunSequence(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("/nonexistent/kitti"), std::string::npos);
}

}  // namespace

// --noise/--blur/--gain-jitter on a real data set degrade its images as they
// are read (they used to be ignored without a word), the same on every read.
TEST(OpenSequence, NuisancesApplyToRealImages) {
  const char* env = std::getenv("VO_DATA_DIR");
  const std::string dir =
      (env ? std::string(env) : std::string(VO_SOURCE_DIR) + "/../shared/data") + "/kitti-06-000-050";
  if (!std::filesystem::exists(dir + "/calib.txt")) GTEST_SKIP() << "needs " << dir;
  vo::RunOptions o;
  o.config = Preset();
  o.kitti = dir;
  o.last = 2;
  auto clean = vo::OpenSequence(o);
  ASSERT_TRUE(clean.ok()) << clean.status().message();
  o.noise = 4.0;
  o.blur = 3.0;
  o.gain_jitter = 0.15;
  auto a = vo::OpenSequence(o), b = vo::OpenSequence(o);
  ASSERT_TRUE(a.ok() && b.ok());
  bool warned = false;
  for (const std::string& w : a->warnings) warned |= w.find("degraded") != std::string::npos;
  EXPECT_TRUE(warned);
  auto f0 = clean->read(1), f1 = a->read(1), f2 = b->read(1);
  ASSERT_TRUE(f0.ok() && f1.ok() && f2.ok());
  EXPECT_EQ(cv::norm(f1->left, f2->left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(f1->right, f2->right, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(f0->left, f1->left, cv::NORM_L1) / f0->left.total(), 2.0);
  o.seed = 2;  // another draw of the noise
  auto c = vo::OpenSequence(o);
  ASSERT_TRUE(c.ok());
  auto f3 = c->read(1);
  ASSERT_TRUE(f3.ok());
  EXPECT_GT(cv::norm(f1->left, f3->left, cv::NORM_INF), 0.0);
}
