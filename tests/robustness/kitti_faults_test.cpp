// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Faults in the image stream on real KITTI frames (sequence 06, frames 0-50 in
// /work/shared/data/kitti-06-000-050, or $VO_DATA_DIR/kitti-06-000-050): the
// same contract as stream_faults_test.cpp, bounded by the clean run's error
// plus an allowance per case (docs/robustness.md).
#include <cstdio>
#include <cstdlib>
#include <map>

#include <gtest/gtest.h>

#include "robustness/fault_harness.h"
#include "support/data_dir.h"
#include "vo/io/kitti.h"

namespace vo {
namespace robustness {
namespace {

constexpr int kFrames = 16;  // ~0.8 m/frame: 12 m of road
constexpr int kFault = 6;

std::string DataDir() { return testing::SharedDataDir() + "/kitti-06-000-050"; }

struct Data {
  bool ok = false;
  StereoCamera camera;
  std::vector<Sample> frames;  // frames 0 .. kFrames+3 (drops need 4 more)
};

const Data& Load() {
  static Data d = [] {
    Data out;
    KittiOptions o;
    o.last = kFrames + 3;
    auto seq = KittiSequence::Open(DataDir(), o);
    if (!seq.ok() || !seq->has_ground_truth()) return out;
    out.camera = seq->camera();
    for (int i = 0; i < seq->size(); ++i) {
      auto f = seq->Read(i);
      if (!f.ok()) return out;
      Sample s;
      s.frame = *f;
      s.T_world_cam = seq->ground_truth()[static_cast<std::size_t>(i)];
      out.frames.push_back(std::move(s));
    }
    out.ok = true;
    return out;
  }();
  return d;
}

std::vector<Sample> Clean() {
  std::vector<Sample> s(Load().frames.begin(), Load().frames.begin() + kFrames);
  for (auto& x : s) x.frame = Clone(x.frame);
  return s;
}

#define NEED_DATA()                                                   \
  if (!Load().ok) GTEST_SKIP() << "needs " << DataDir() << " (with poses.txt)"

RunResult RunPreset(const std::string& preset, const std::vector<Sample>& s, const std::string& label) {
  auto p = BuildPreset(preset, Load().camera);
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  if (!p.ok()) return {};
  RunResult r = Run(&*p, s);
  Log("kitti_" + label + "/" + preset, r);
  return r;
}

const RunResult& CleanRun(const std::string& preset) {
  static std::map<std::string, RunResult> cache;
  auto it = cache.find(preset);
  if (it != cache.end()) return it->second;
  return cache[preset] = RunPreset(preset, Clean(), "clean");
}

void Check(const RunResult& run, const std::string& preset, int last_faulty, double allow_m,
           double allow_deg, const std::string& label) {
  const RunResult& c = CleanRun(preset);
  ExpectRecovers(run, last_faulty, c.final_translation_error_m + allow_m,
                 c.final_rotation_error_deg + allow_deg, "kitti_" + label + "/" + preset);
}

void ExpectReported(const RunResult& run, const std::vector<Sample>& s, int i, const std::string& label) {
  const MotionResult& r = run.results.at(static_cast<std::size_t>(i));
  if (!r.success) {
    EXPECT_FALSE(r.failure_reason.empty()) << label;
    EXPECT_FALSE(r.covariance_valid) << label;
    return;
  }
  const double good = MedianGoodTrace(run, s);
  ASSERT_TRUE(r.covariance_valid) << label;
  std::printf("[kitti_%s]   frame %d succeeded: cov trace %.3g vs good median %.3g\n", label.c_str(), i,
              CovTrace(r), good);
  EXPECT_GT(CovTrace(r), good) << label << " frame " << i;
}

TEST(KittiFaults, CleanBaseline) {
  NEED_DATA();
  for (const auto& preset : Presets()) {
    const RunResult& r = CleanRun(preset);
    for (const auto& m : r.results) EXPECT_TRUE(m.success) << preset << ": " << m.failure_reason;
    EXPECT_LE(r.final_translation_error_m, 0.03 * r.path_length_m) << preset;  // < 3 %
  }
}

TEST(KittiFaults, BlackFrames) {
  NEED_DATA();
  for (const auto& preset : Presets()) {
    auto s = Clean();
    for (int i : {kFault, kFault + 1}) {
      Fill(&s[i].frame, 0);
      s[i].faulty = true;
    }
    RunResult r = RunPreset(preset, s, "black");
    for (int i : {kFault, kFault + 1}) ExpectReported(r, s, i, "black/" + preset);
    Check(r, preset, kFault + 1, 0.5, 1.0, "black");
  }
}

TEST(KittiFaults, DuplicatedFrame) {
  NEED_DATA();
  for (const auto& preset : Presets()) {
    auto s = Clean();
    s[kFault].frame = Clone(s[kFault - 1].frame);
    s[kFault].T_world_cam = s[kFault - 1].T_world_cam;
    RunResult r = RunPreset(preset, s, "duplicate");
    const MotionResult& d = r.results.at(kFault);
    // Byte-identical images; the true motion is 0 (0.8 m/frame otherwise).
    // Measured: jpl < 1 mm, best 3.5 cm, johansson 11 cm (its time matching
    // is boxed around the constant-velocity prediction, which excludes the
    // zero-motion matches): a weakness, bounded here at 0.15 m.
    std::printf("[kitti_duplicate/%s]   duplicate motion |t| %.4f m\n", preset.c_str(),
                d.T_prev_curr.translation().norm());
    if (d.success) {
      EXPECT_LT(d.T_prev_curr.translation().norm(), 0.15) << preset;
    }
    Check(r, preset, kFault, 0.3, 1.0, "duplicate");
  }
}

TEST(KittiFaults, DroppedFramesJumpOfFive) {
  NEED_DATA();
  for (const auto& preset : Presets()) {
    std::vector<Sample> s;
    for (int i = 0; i < kFrames + 4; ++i) {
      if (i >= kFault && i < kFault + 4) continue;
      s.push_back(Load().frames[static_cast<std::size_t>(i)]);
    }
    s[kFault].faulty = true;
    RunResult r = RunPreset(preset, s, "drop5");
    const MotionResult& j = r.results.at(kFault);
    const Eigen::Isometry3d gt = s[kFault - 1].T_world_cam.inverse() * s[kFault].T_world_cam;
    std::printf("[kitti_drop5/%s]   jump: success %d, |t| %.3f m (true %.3f m)\n", preset.c_str(),
                j.success ? 1 : 0, j.T_prev_curr.translation().norm(), gt.translation().norm());
    // 4 frames more of road than the clean run; johansson underestimates the
    // 6 m jump by ~1.3 m while reporting success: allow 1.5 m more. A preset
    // whose trackers lose the jump (jpl: its 11x11 correlation templates do not
    // survive the 6 m, ~1.5x scale change of near points; 13 of 75 tracked even
    // with 160 px windows) must report it and fall back; the fallback's own
    // error is then allowed on top, and every later frame must succeed.
    double allow = 1.5;
    if (!j.success) {
      EXPECT_FALSE(j.failure_reason.empty()) << preset;
      EXPECT_FALSE(j.fallback.empty()) << preset;
      EXPECT_FALSE(j.covariance_valid) << preset;
      allow += (j.T_prev_curr.translation() - gt.translation()).norm();
    }
    Check(r, preset, kFault, allow, 1.0, "drop5");
  }
}

TEST(KittiFaults, SuddenExposureChange) {
  NEED_DATA();
  for (const auto& preset : Presets()) {
    auto s = Clean();
    for (int i = kFault; i < kFrames; ++i) Exposure(&s[i].frame, 0.6, 40.0);
    s[kFault].faulty = true;
    RunResult r = RunPreset(preset, s, "exposure");
    Check(r, preset, kFault, 0.3, 1.0, "exposure");
  }
}

TEST(KittiFaults, MotionBlur) {
  NEED_DATA();
  for (const auto& preset : Presets()) {
    auto s = Clean();
    MotionBlur(&s[kFault].frame, 15);
    s[kFault].faulty = true;
    RunResult r = RunPreset(preset, s, "blur");
    ExpectReported(r, s, kFault, "blur/" + preset);
    Check(r, preset, kFault, 0.5, 1.0, "blur");
    // With blur_floor a blurred pair that succeeds covers its own error
    // (stream_faults_test.cpp BlurredPairCoversItsError on the room world).
    for (int i : {kFault, kFault + 1}) {
      if (!HasBlurFloor(preset) || !r.results.at(static_cast<std::size_t>(i)).success) continue;
      const double d2 = SquaredMahalanobisError(r, s, i);
      std::printf("[blur/%s]   frame %d: floor %.2f px, squared Mahalanobis distance %.1f\n",
                  preset.c_str(), i, r.results[static_cast<std::size_t>(i)].blur_floor_px, d2);
      EXPECT_LE(d2, 22.46) << preset << " frame " << i << " (chi^2_6 at 0.999)";
    }
  }
}

TEST(KittiFaults, OneCameraFrozen) {
  NEED_DATA();
  for (const auto& preset : Presets()) {
    auto s = Clean();
    for (int i = kFault; i < kFault + 3; ++i) {
      s[i].frame.right = s[kFault - 1].frame.right.clone();
      s[i].faulty = true;
    }
    RunResult r = RunPreset(preset, s, "frozen_right");
    for (int i = kFault; i < kFault + 3; ++i) ExpectReported(r, s, i, "frozen_right/" + preset);
    // Detected by the pipeline (frames fail with "camera frozen?"); before
    // that check best integrated a wrong motion (1.8 m final error).
    for (int i = kFault; i < kFault + 3; ++i) {
      EXPECT_FALSE(r.results.at(static_cast<std::size_t>(i)).success) << preset << " frame " << i;
    }
    Check(r, preset, kFault + 2, 0.3, 1.0, "frozen_right");
  }
}

}  // namespace
}  // namespace robustness
}  // namespace vo
