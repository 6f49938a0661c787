// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Every preset in configs/ runs end to end on the real KITTI subsets and on the
// synthetic drive, without a failed frame and within its accuracy bound; the
// same run twice gives bit-identical poses.
// vo-test-cost: 100
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <sys/stat.h>
#include <vector>

#include <gtest/gtest.h>

#include "support/data_dir.h"
#include "support/presets.h"
#include "vo/eval/metrics.h"
#include "vo/io/kitti.h"
#include "vo/pipeline.h"
#include "vo/sim/world.h"

namespace vo {
namespace {

std::string DataDir() { return testing::SharedDataDir(); }

bool Exists(const std::string& p) {
  struct stat st {};
  return stat(p.c_str(), &st) == 0;
}

struct Preset {
  const char* name;
  double kitti_t_err_pct;   // bound on kitti-06-000-050 (segments 5..50 m)
  double kitti_r_err;       // deg/m
  double sim_t_err_pct;     // bound on the 150-frame synthetic drive (segments 10..100 m)
};

std::ostream& operator<<(std::ostream& os, const Preset& p) { return os << p.name; }

struct RunResult {
  std::vector<Eigen::Isometry3d> poses;
  int failed = 0;
  std::string first_failure;
};

template <typename ReadFn>
RunResult RunPipeline(Pipeline* p, int n, ReadFn read) {
  RunResult out;
  for (int i = 0; i < n; ++i) {
    StatusOr<StereoFrame> f = read(i);
    EXPECT_TRUE(f.ok()) << f.status().ToString();
    if (!f.ok()) break;
    auto r = p->Process(*f);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    if (!r.ok()) break;
    if (!r->success) {
      if (out.failed++ == 0) out.first_failure = "frame " + std::to_string(i) + ": " + r->failure_reason;
    }
    out.poses.push_back(r->T_world_curr);
  }
  return out;
}

// Runs `preset` over a whole KITTI-layout folder; every frame must be processed.
void RunKitti(const std::string& preset, const std::string& dir,
              std::vector<Eigen::Isometry3d>* ground_truth, RunResult* run) {
  auto seq = KittiSequence::Open(dir);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  auto p = testing::BuildPreset(preset, seq->camera());
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  *run = RunPipeline(&*p, seq->size(), [&](int i) { return seq->Read(i); });
  ASSERT_EQ(static_cast<int>(run->poses.size()), seq->size());
  EXPECT_EQ(run->failed, 0) << run->first_failure;
  *ground_truth = seq->ground_truth();
}

class PresetTest : public ::testing::TestWithParam<Preset> {};

TEST_P(PresetTest, RunsKitti06WithoutFailureWithinBound) {
  const std::string dir = DataDir() + "/kitti-06-000-050";
  if (!Exists(dir)) GTEST_SKIP() << "needs " << dir;
  std::vector<Eigen::Isometry3d> gt;
  RunResult run;
  ASSERT_NO_FATAL_FAILURE(RunKitti(GetParam().name, dir, &gt, &run));
  eval::EvalOptions eo;
  eo.segment_lengths_m = {5, 10, 20, 30, 40, 50};
  auto e = eval::Evaluate(gt, run.poses, eo);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  std::cout << GetParam().name << " kitti-06: t_err " << e->t_err_pct << " %, r_err "
            << e->r_err_deg_per_m << " deg/m, endpoint " << e->endpoint_err_pct << " %\n";
  EXPECT_LE(e->t_err_pct, GetParam().kitti_t_err_pct);
  EXPECT_LE(e->r_err_deg_per_m, GetParam().kitti_r_err);
}

TEST_P(PresetTest, RunsKittiRawWithoutFailure) {
  const std::string dir = DataDir() + "/kitti-raw-0926-0001";
  if (!Exists(dir)) GTEST_SKIP() << "needs " << dir;
  std::vector<Eigen::Isometry3d> gt;
  RunResult run;
  ASSERT_NO_FATAL_FAILURE(RunKitti(GetParam().name, dir, &gt, &run));
}

TEST_P(PresetTest, RunsTheSyntheticDriveWithinBoundAndDeterministically) {
  auto sc = sim::MakeScenario("drive", 150, 1);
  ASSERT_TRUE(sc.ok()) << sc.status().ToString();
  std::vector<StereoFrame> frames;
  for (int i = 0; i < static_cast<int>(sc->T_world_cam.size()); ++i) {
    StereoFrame f;
    ASSERT_TRUE(sim::RenderStereo(*sc->world, sc->camera, sc->T_world_cam[static_cast<std::size_t>(i)],
                                  sim::RenderOptions(), 1000 + static_cast<std::uint64_t>(i), &f)
                    .ok());
    f.index = i;
    f.timestamp = 0.1 * i;
    frames.push_back(f);
  }
  std::vector<Eigen::Isometry3d> gt;
  for (const Eigen::Isometry3d& T : sc->T_world_cam) gt.push_back(sc->T_world_cam.front().inverse() * T);
  RunResult runs[2];
  for (RunResult& run : runs) {
    auto p = testing::BuildPreset(GetParam().name, sc->camera);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    run = RunPipeline(&*p, static_cast<int>(frames.size()), [&](int i) { return StatusOr<StereoFrame>(frames[static_cast<std::size_t>(i)]); });
    ASSERT_EQ(run.poses.size(), frames.size());
  }
  EXPECT_EQ(runs[0].failed, 0) << runs[0].first_failure;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ASSERT_EQ(0, std::memcmp(runs[0].poses[i].matrix().data(), runs[1].poses[i].matrix().data(),
                             16 * sizeof(double)))
        << "frame " << i << " differs between two identical runs";
  }
  eval::EvalOptions eo;
  eo.segment_lengths_m = {10, 20, 50, 100};
  auto e = eval::Evaluate(gt, runs[0].poses, eo);
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  std::cout << GetParam().name << " synthetic drive (" << e->path_m << " m): t_err " << e->t_err_pct
            << " %, r_err " << e->r_err_deg_per_m << " deg/m\n";
  EXPECT_LE(e->t_err_pct, GetParam().sim_t_err_pct);
}

// Issue 7: on kitti-raw-0926-0001 (no ground truth) the three presets'
// trajectories agree within 2 % of the distance: |end_a - end_b| over the mean
// of their path lengths, every pair. Measured (session 2): best-jpl 0.57 %,
// best-johansson 0.21 %, jpl-johansson 0.78 %.
TEST(PresetAgreement, KittiRawEndpointsAgreeWithinTwoPercent) {
  const std::string dir = DataDir() + "/kitti-raw-0926-0001";
  if (!Exists(dir)) GTEST_SKIP() << "needs " << dir;
  const char* names[3] = {"best", "jpl", "johansson"};
  RunResult runs[3];
  for (int k = 0; k < 3; ++k) {
    std::vector<Eigen::Isometry3d> gt;
    ASSERT_NO_FATAL_FAILURE(RunKitti(names[k], dir, &gt, &runs[k]));
    ASSERT_FALSE(runs[k].poses.empty());
  }
  auto path = [](const RunResult& r) {
    double L = 0;
    for (std::size_t i = 1; i < r.poses.size(); ++i) {
      L += (r.poses[i].translation() - r.poses[i - 1].translation()).norm();
    }
    return L;
  };
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) {
      const double L = 0.5 * (path(runs[a]) + path(runs[b]));
      const double d =
          (runs[a].poses.back().translation() - runs[b].poses.back().translation()).norm();
      std::cout << names[a] << " vs " << names[b] << ": endpoints " << d << " m apart = "
                << 100.0 * d / L << " % of " << L << " m\n";
      EXPECT_LE(d, 0.02 * L) << names[a] << " vs " << names[b];
    }
  }
}

// Bounds are issue 7's targets: jpl and johansson t_err <= 2 % on kitti-06,
// best t_err <= 0.7 % and r_err <= 0.02 deg/m; best <= 0.5 % on the (short,
// 150-frame) synthetic drive. Measured values: docs/results.md.
INSTANTIATE_TEST_SUITE_P(Configs, PresetTest,
                         ::testing::Values(Preset{"jpl", 2.0, 0.05, 2.0},
                                           Preset{"johansson", 2.0, 0.10, 2.0},
                                           Preset{"best", 0.7, 0.02, 0.5}),
                         [](const ::testing::TestParamInfo<Preset>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace vo
