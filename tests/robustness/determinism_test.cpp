// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Determinism (issue 8): the same frames and preset give byte-identical
// trajectories and covariances across runs and across OpenCV thread counts
// (OpenCV's own functions may use cv::parallel_for_) and across vo's own
// `threads:` (issue 17).
#include <cstring>

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>

#include "robustness/fault_harness.h"
#include "vo/io/trajectory.h"
#include "vo/sim/world.h"

namespace vo {
namespace robustness {
namespace {

std::vector<Sample> Frames() {
  static const std::vector<Sample> frames = [] {
    std::vector<Sample> s;
    auto sc = sim::MakeScenario("forward", 10, 3);
    EXPECT_TRUE(sc.ok());
    sim::RenderOptions ro;
    ro.noise_sigma = 2.0;
    for (int i = 0; i < 10; ++i) {
      Sample x;
      x.T_world_cam = sc->T_world_cam[static_cast<std::size_t>(i)];
      EXPECT_TRUE(sim::RenderStereo(*sc->world, sc->camera, x.T_world_cam, ro,
                                    static_cast<std::uint64_t>(i + 1), &x.frame)
                      .ok());
      s.push_back(std::move(x));
    }
    // A fault in the middle exercises the failure path too.
    Fill(&s[5].frame, 0);
    return s;
  }();
  return frames;
}

// Every byte of the outputs that matter: poses (as written to a KITTI file
// and as raw doubles), covariances, success flags and reasons.
std::string Fingerprint(const std::string& preset, int threads = 1) {
  auto p = BuildPreset(preset, sim::DefaultTestCamera(), threads);
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  if (!p.ok()) return "";
  RunResult r = Run(&*p, Frames());
  std::string out;
  for (const auto& m : r.results) {
    out += FormatKittiPose(m.T_world_curr) + "\n";
    out.append(reinterpret_cast<const char*>(m.T_world_curr.matrix().data()), 16 * sizeof(double));
    out.append(reinterpret_cast<const char*>(m.covariance.data()), 36 * sizeof(double));
    out += (m.success ? "1" : "0") + m.failure_reason + m.fallback + std::to_string(m.num_inliers);
  }
  return out;
}

TEST(Determinism, SamePresetTwiceIsByteIdentical) {
  for (const auto& preset : Presets()) {
    const std::string a = Fingerprint(preset);
    const std::string b = Fingerprint(preset);
    ASSERT_FALSE(a.empty());
    EXPECT_TRUE(a == b) << preset << ": two runs differ";
  }
}

TEST(Determinism, TheRefinerPresetIsByteIdenticalAcrossRunsAndThreads) {
  // Issue 13: best + window_ba (the refined poses are T_world_curr), the
  // faulty frame 5 restarting the window.
  const std::string preset = "experiments/best_window_ba";
  const int threads = cv::getNumThreads();
  const std::string a = Fingerprint(preset);
  const std::string b = Fingerprint(preset);
  cv::setNumThreads(1);
  const std::string one = Fingerprint(preset);
  cv::setNumThreads(threads);
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "two runs differ";
  EXPECT_TRUE(a == one) << "1 thread differs from " << threads;
}

TEST(Determinism, OneThreadAndDefaultThreadsAreByteIdentical) {
  const int threads = cv::getNumThreads();
  std::printf("OpenCV default threads: %d\n", threads);
  for (const auto& preset : Presets()) {
    cv::setNumThreads(threads);
    const std::string many = Fingerprint(preset);
    cv::setNumThreads(1);
    const std::string one = Fingerprint(preset);
    cv::setNumThreads(4);
    const std::string four = Fingerprint(preset);
    cv::setNumThreads(threads);
    EXPECT_TRUE(many == one) << preset << ": 1 thread differs from " << threads;
    EXPECT_TRUE(many == four) << preset << ": 4 threads differ from " << threads;
  }
}

TEST(Determinism, PipelineThreadsGiveByteIdenticalOutput) {
  // `pipeline: threads:` runs the two images' pyramids and detections and the
  // stereo matcher's chunks at once; nothing it produces may change.
  for (const auto& preset : Presets()) {
    const std::string one = Fingerprint(preset, 1);
    const std::string two = Fingerprint(preset, 2);
    const std::string three = Fingerprint(preset, 3);
    ASSERT_FALSE(one.empty());
    EXPECT_TRUE(one == two) << preset << ": threads 2 differs from 1";
    EXPECT_TRUE(one == three) << preset << ": threads 3 differs from 1";
  }
}

TEST(Determinism, ThreadsOutOfRangeIsRefusedByName) {
  for (int bad : {0, 65}) {
    auto p = BuildPreset("best", sim::DefaultTestCamera(), bad);
    ASSERT_FALSE(p.ok());
    EXPECT_NE(p.status().message().find("threads"), std::string::npos) << p.status().message();
  }
}

}  // namespace
}  // namespace robustness
}  // namespace vo
