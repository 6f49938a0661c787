// vo-test-libs: vo_core vo_io vo_camera vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/io/trajectory.h"

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "vo/geometry/so3.h"

namespace vo {
namespace {
namespace fs = std::filesystem;

std::vector<Eigen::Isometry3d> RandomPoses(int n) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0, 1);
  std::vector<Eigen::Isometry3d> p;
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = ExpSO3(Eigen::Vector3d(g(rng), g(rng), g(rng)));
    T.translation() = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 100.0;
    p.push_back(T);
  }
  return p;
}

std::string Tmp(const std::string& name) { return (fs::temp_directory_path() / name).string(); }

TEST(Trajectory, KittiRoundTrip) {
  const auto poses = RandomPoses(50);
  const std::string p = Tmp("vo_traj_rt.kitti");
  ASSERT_TRUE(WriteKittiPoses(p, poses).ok());
  auto r = ReadKittiPoses(p);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_LT((r->at(i).matrix() - poses[i].matrix()).cwiseAbs().maxCoeff(), 1e-9);
  }
  fs::remove(p);
}

TEST(Trajectory, TumRoundTrip) {
  Trajectory t;
  t.poses = RandomPoses(30);
  for (int i = 0; i < 30; ++i) t.timestamps.push_back(1403715273.262142976 + 0.05 * i);
  const std::string p = Tmp("vo_traj_rt.tum");
  ASSERT_TRUE(WriteTrajectory(p, t, TrajectoryFormat::kTum).ok());
  auto r = ReadTrajectory(p, TrajectoryFormat::kTum);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->poses.size(), 30u);
  for (int i = 0; i < 30; ++i) {
    EXPECT_NEAR(r->timestamps[i], t.timestamps[i], 1e-6);
    EXPECT_LT((r->poses[i].matrix() - t.poses[i].matrix()).cwiseAbs().maxCoeff(), 1e-9);
  }
  fs::remove(p);
}

TEST(Trajectory, WriterFlushesEveryPose) {
  const std::string p = Tmp("vo_traj_flush.txt");
  auto w = TrajectoryWriter::Open(p, TrajectoryFormat::kKitti);
  ASSERT_TRUE(w.ok());
  const auto poses = RandomPoses(3);
  for (const auto& T : poses) ASSERT_TRUE((*w)->Append(0, T).ok());
  // Read while the writer is still open (an interrupted run).
  auto r = ReadKittiPoses(p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->size(), 3u);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::nan("");
  EXPECT_FALSE((*w)->Append(0, bad).ok());
  EXPECT_TRUE((*w)->Close().ok());
  EXPECT_FALSE((*w)->Append(0, poses[0]).ok());
  fs::remove(p);
}

TEST(Trajectory, MalformedLinesNameFileAndLine) {
  const std::string p = Tmp("vo_traj_bad.txt");
  std::ofstream(p) << "# comment\n1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n";
  auto r = ReadKittiPoses(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("vo_traj_bad.txt:3: 11 numbers"), std::string::npos)
      << r.status().message();
  std::ofstream(p) << "2 0 0 0 0 1 0 0 0 0 1 0\n";
  r = ReadKittiPoses(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not a rotation"), std::string::npos);
  std::ofstream(p) << "0.0 1 2 3 0 0 0 0\n";
  auto t = ReadTrajectory(p, TrajectoryFormat::kTum);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find(":1:"), std::string::npos);
  EXPECT_FALSE(ReadKittiPoses("/nonexistent/file.txt").ok());
  EXPECT_FALSE(ParseTrajectoryFormat("euroc").ok());
  EXPECT_TRUE(ParseTrajectoryFormat("tum").ok());
  fs::remove(p);
}

TEST(FrameStats, WritesHeaderAndRows) {
  const std::string p = Tmp("vo_stats.csv");
  auto w = FrameStatsWriter::Open(p);
  ASSERT_TRUE(w.ok());
  MotionResult r;
  r.frame_index = 1;
  r.success = true;
  r.num_features = 300;
  r.num_matches = 200;
  r.num_inliers = 150;
  r.total_ms = 12.5;
  r.covariance_valid = true;
  r.covariance = Matrix6d::Identity() * 1e-4;
  r.stages = {{"detector", "fast", 3.0, 0, 300, ""}, {"motion_solver", "lm", 2.0, 200, 150, ""}};
  ASSERT_TRUE((*w)->Append(r).ok());
  r.frame_index = 2;
  r.success = false;
  r.failure_reason = "too few matches, 3 < 6";
  r.fallback = "constant_velocity";
  r.covariance_valid = false;
  r.stages.push_back({"extra", "x", 1.5, 0, 0, ""});
  ASSERT_TRUE((*w)->Append(r).ok());
  // Issue 15: with a platform prior of 0.1 m and VO's 0.075 m, slip 0.25; a
  // failed frame has the prior's distance but no slip.
  MotionPrior prior;
  prior.valid = true;
  prior.T_prev_curr.translation() = Eigen::Vector3d(0, 0.06, 0.08);
  r.frame_index = 3;
  r.success = true;
  r.failure_reason.clear();
  r.fallback.clear();
  r.stages.pop_back();
  r.T_prev_curr.translation() = Eigen::Vector3d(0, 0, 0.075);
  r.stationary = true;  // the column says so (the pose is not checked here)
  r.blur_floor_px = 2.5;
  ASSERT_TRUE((*w)->Append(r, &prior).ok());
  r.success = false;
  r.stationary = false;
  r.blur_floor_px = 0.0;
  ASSERT_TRUE((*w)->Append(r, &prior).ok());
  ASSERT_TRUE((*w)->Close().ok());
  std::ifstream in(p);
  std::string header, row1, row2, row3, row4;
  std::getline(in, header);
  std::getline(in, row1);
  std::getline(in, row2);
  std::getline(in, row3);
  std::getline(in, row4);
  EXPECT_EQ(header,
            "frame,success,failure_reason,fallback,features,matches,inliers,prediction,hypotheses,"
            "prediction_inliers,detector_ms,"
            "detector_in,detector_out,motion_solver_ms,motion_solver_in,motion_solver_out,"
            "other_ms,total_ms,cov_rx,cov_ry,cov_rz,cov_tx,cov_ty,cov_tz,prior_m,slip,stationary,blur_floor_px");
  EXPECT_EQ(row1,
            "1,1,,,300,200,150,,0,0,3,0,300,2,200,150,0,12.5,0.0001,0.0001,0.0001,0.0001,0.0001,0.0001,"
            ",,0,0");
  EXPECT_EQ(row2,
            "2,0,\"too few matches, 3 < 6\",constant_velocity,300,200,150,,0,0,3,0,300,2,200,150,1.5,12.5,"
            ",,,,,,,,0,0");
  EXPECT_EQ(row3, "3,1,,,300,200,150,,0,0,3,0,300,2,200,150,0,12.5,,,,,,,0.1,0.25,1,2.5");
  EXPECT_EQ(row4, "3,0,,,300,200,150,,0,0,3,0,300,2,200,150,0,12.5,,,,,,,0.1,,0,0");
  fs::remove(p);
}

}  // namespace
}  // namespace vo
