// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Issue 15: runs with the platform's dead-reckoned prior (RunOptions::prior).
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "vo/app/run.h"
#include "vo/io/trajectory.h"
#include "vo/sim/simulate.h"
#include "vo/sim/trajectories.h"
#include "vo/sim/world.h"

namespace {
namespace fs = std::filesystem;

std::string Preset(const char* name) { return std::string(VO_SOURCE_DIR) + "/configs/" + name + ".yaml"; }

vo::RunOptions RoverSlip(const char* preset, int frames) {
  vo::RunOptions o;
  o.config = Preset(preset);
  o.simulate = "rover_slip";
  o.frames = frames;
  o.seed = 6;
  // Noise: without it a stuck rover's images repeat byte for byte, and the
  // pipeline reports a duplicated frame without tracking.
  o.noise = 2;
  o.prior = vo::kScenarioPrior;
  return o;
}

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

int Column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t k = 0; k < header.size(); ++k) {
    if (header[k] == name) return static_cast<int>(k);
  }
  return -1;
}

TEST(PriorRunOptions, RefusesInconsistentOptions) {
  vo::RunOptions o = RoverSlip("jpl", 10);
  o.imu_prior = true;
  EXPECT_NE(o.Validate().message().find("only one of prior and imu_prior"), std::string::npos);
  o = RoverSlip("jpl", 10);
  o.prior.clear();
  o.prior_frame = "/some/frame.txt";
  EXPECT_NE(o.Validate().message().find("prior_frame needs prior"), std::string::npos);
  o = RoverSlip("jpl", 10);
  o.simulate.clear();
  o.kitti = "/some/kitti";
  EXPECT_NE(o.Validate().message().find("needs simulate"), std::string::npos);
  o = RoverSlip("jpl", 10);
  o.prior_sigma.rotation_sigma_deg = -1;
  EXPECT_NE(o.Validate().message().find("rotation_sigma_deg"), std::string::npos)
      << o.Validate().message();
  // A scenario without a prior of its own.
  o = RoverSlip("jpl", 10);
  o.simulate = "rover";
  auto s = vo::OpenSequence(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("has no platform prior"), std::string::npos);
}

TEST(PriorRunOptions, APriorFileShorterThanTheDataSetNamesTheFrame) {
  const std::string path = ::testing::TempDir() + "/short_prior.txt";
  ASSERT_TRUE(vo::WriteKittiPoses(path, std::vector<Eigen::Isometry3d>(4, Eigen::Isometry3d::Identity())).ok());
  vo::RunOptions o = RoverSlip("jpl", 10);
  o.prior = path;
  auto s = vo::OpenSequence(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("the prior has 4 poses, frame 4 needs one"), std::string::npos)
      << s.status().message();
}

// The rover stuck (the wheels say 8 cm per frame, it stands still): VO
// reports <= 1 cm per frame; stats.csv carries the prior's distance and the
// slip; prior_kitti.txt is the prior's camera trajectory.
TEST(PriorRun, StuckStretchIsSeenAndTheSlipReported) {
  const std::string out = ::testing::TempDir() + "/vo_prior_run_stuck";
  fs::remove_all(out);
  vo::RunOptions o = RoverSlip("jpl", 24);
  o.out = out;
  auto s = vo::RunSequence(o);
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->failed, 0);
  const vo::sim::RoverSlipDrive d = vo::sim::RoverSlipTrajectory(24, 6);
  ASSERT_GT(d.stuck_first, 0);
  auto rows = ReadCsv(out + "/stats.csv");
  ASSERT_EQ(rows.size(), 25u);
  const int c_prior = Column(rows[0], "prior_m"), c_slip = Column(rows[0], "slip");
  ASSERT_GE(c_prior, 0);
  ASSERT_GE(c_slip, 0);
  for (int i = d.stuck_first; i <= d.stuck_last; ++i) {
    const Eigen::Isometry3d m = s->T_world_cam[static_cast<std::size_t>(i - 1)].inverse() *
                                s->T_world_cam[static_cast<std::size_t>(i)];
    EXPECT_LE(m.translation().norm(), 0.01) << "frame " << i;
    const auto& row = rows[static_cast<std::size_t>(i + 1)];
    ASSERT_GT(row.size(), static_cast<std::size_t>(c_slip));
    EXPECT_NEAR(std::stod(row[static_cast<std::size_t>(c_prior)]), 0.08, 0.005) << "frame " << i;
    EXPECT_GT(std::stod(row[static_cast<std::size_t>(c_slip)]), 0.85) << "frame " << i;
  }
  // Driving frames before it: slip within the scenario's 15-40 % (+-10 %).
  for (int i = 2; i < d.stuck_first; ++i) {
    const double slip = d.slip[static_cast<std::size_t>(i)];
    if (slip <= 0) continue;
    const auto& row = rows[static_cast<std::size_t>(i + 1)];
    EXPECT_NEAR(std::stod(row[static_cast<std::size_t>(c_slip)]), slip, 0.1) << "frame " << i;
  }
  auto prior_traj = vo::ReadKittiPoses(out + "/prior_kitti.txt");
  ASSERT_TRUE(prior_traj.ok());
  ASSERT_EQ(prior_traj->size(), 24u);
  EXPECT_TRUE(prior_traj->front().isApprox(Eigen::Isometry3d::Identity(), 1e-9));
  fs::remove_all(out);
}

// The same prior from files (vo_simulate's prior.txt and prior_frame.txt)
// gives the same trajectory as the scenario's own. With jpl: johansson's
// differs by ~2 mm because calib.txt's 12 digits move the baseline by an ulp
// and brief_stereo's epipolar_threshold 2.0 sits on integer row offsets (a
// known sensitivity, issue 12 notes), which has nothing to do with the prior.
TEST(PriorRun, PriorFilesEqualTheScenarioPrior) {
  auto sc = vo::sim::MakeScenario("rover_slip", 12, 6);
  ASSERT_TRUE(sc.ok());
  const std::string data = ::testing::TempDir() + "/vo_prior_run_data";
  fs::remove_all(data);
  ASSERT_TRUE(vo::sim::WriteKittiScenario(*sc, data).ok());
  vo::RunOptions from_files;
  from_files.config = Preset("jpl");
  from_files.kitti = data;
  from_files.prior = data + "/prior.txt";
  from_files.prior_frame = data + "/prior_frame.txt";
  vo::RunOptions own = RoverSlip("jpl", 12);
  own.noise = 0;  // the files hold noise-free images
  auto a = vo::RunSequence(from_files);
  auto b = vo::RunSequence(own);
  ASSERT_TRUE(a.ok()) << a.status().message();
  ASSERT_TRUE(b.ok()) << b.status().message();
  ASSERT_EQ(a->T_world_cam.size(), b->T_world_cam.size());
  for (std::size_t i = 0; i < a->T_world_cam.size(); ++i) {
    EXPECT_LT((a->T_world_cam[i].matrix() - b->T_world_cam[i].matrix()).norm(), 1e-6) << i;
  }
  fs::remove_all(data);
}

// "A prior is evidence, not truth": a confident prior that says the rover
// stands still while it drives does not drag VO along.
TEST(PriorRun, AConfidentWrongPriorDoesNotDragTheEstimate) {
  const std::string path = ::testing::TempDir() + "/standing_prior.txt";
  ASSERT_TRUE(vo::WriteKittiPoses(path, std::vector<Eigen::Isometry3d>(20, Eigen::Isometry3d::Identity())).ok());
  for (const char* preset : {"jpl", "johansson", "best"}) {
    vo::RunOptions o = RoverSlip(preset, 12);
    o.prior = path;
    o.prior_sigma.translation_sigma_fraction = 0;
    o.prior_sigma.translation_sigma_floor_m = 1e-4;
    o.prior_sigma.rotation_sigma_deg = 1e-3;
    auto s = vo::RunSequence(o);
    ASSERT_TRUE(s.ok()) << s.status().message();
    const vo::sim::RoverSlipDrive d = vo::sim::RoverSlipTrajectory(12, 6);
    for (std::size_t i = 1; i < s->T_world_cam.size(); ++i) {
      const Eigen::Isometry3d est = s->T_world_cam[i - 1].inverse() * s->T_world_cam[i];
      const Eigen::Isometry3d gt = d.T_world_cam[i - 1].inverse() * d.T_world_cam[i];
      EXPECT_LT((est.translation() - gt.translation()).norm(), 0.01)
          << preset << " frame " << i << ": VO " << est.translation().norm() << " m, truth "
          << gt.translation().norm() << " m";
    }
    EXPECT_EQ(s->failed, 0) << preset;
  }
}

}  // namespace

// Issue 12, stops: without any prior, best.yaml's stationary_gate finds the
// stuck stretch from the images alone and reports exactly no translation
// there (stats.csv "stationary" 1), while every driving frame (8 cm per
// frame) keeps its measured motion.
TEST(StationaryRun, TheStuckRoverReportsNoTranslationFromTheImagesAlone) {
  const std::string out = ::testing::TempDir() + "/vo_stationary_run";
  fs::remove_all(out);
  vo::RunOptions o = RoverSlip("best", 24);
  o.prior.clear();
  o.out = out;
  auto s = vo::RunSequence(o);
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->failed, 0);
  const vo::sim::RoverSlipDrive d = vo::sim::RoverSlipTrajectory(24, 6);
  ASSERT_GT(d.stuck_first, 1);
  auto rows = ReadCsv(out + "/stats.csv");
  ASSERT_EQ(rows.size(), 25u);
  const int c = Column(rows[0], "stationary");
  ASSERT_GE(c, 0);
  for (int i = 1; i < 24; ++i) {
    const auto& row = rows[static_cast<std::size_t>(i + 1)];
    ASSERT_GT(row.size(), static_cast<std::size_t>(c));
    const bool stuck = i >= d.stuck_first && i <= d.stuck_last;
    const Eigen::Isometry3d m = s->T_world_cam[static_cast<std::size_t>(i - 1)].inverse() *
                                s->T_world_cam[static_cast<std::size_t>(i)];
    EXPECT_EQ(row[static_cast<std::size_t>(c)], stuck ? "1" : "0") << "frame " << i;
    if (stuck) {
      EXPECT_EQ(m.translation().norm(), 0.0) << "frame " << i;
    } else {
      EXPECT_GT(m.translation().norm(), 0.05) << "frame " << i;
    }
  }
  fs::remove_all(out);
}
