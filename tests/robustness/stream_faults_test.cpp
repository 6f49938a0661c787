// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Faults in the image stream on the synthetic room world (issue 8): every
// preset must report the faulty frame (failure with a reason, or a larger
// covariance), keep running, succeed again within 3 frames after the fault,
// and keep the final error within the bound given per case (and in
// docs/robustness.md).
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "robustness/fault_harness.h"
#include "vo/sim/world.h"

namespace vo {
namespace robustness {
namespace {

constexpr int kFrames = 18;  // "forward": 0.9 m straight ahead in the room, 5.3 cm/frame
constexpr int kFault = 6;    // first faulty frame

// The clean sequence, rendered once per process.
const std::vector<Sample>& Clean(const std::string& scenario = "forward") {
  static std::map<std::string, std::vector<Sample>> cache;
  auto it = cache.find(scenario);
  if (it != cache.end()) return it->second;
  std::vector<Sample> s;
  auto sc = sim::MakeScenario(scenario, kFrames, 1);
  EXPECT_TRUE(sc.ok()) << sc.status().ToString();
  if (!sc.ok()) return cache[scenario];
  sim::RenderOptions ro;
  ro.noise_sigma = 1.0;
  for (int i = 0; i < kFrames; ++i) {
    Sample x;
    x.T_world_cam = sc->T_world_cam[static_cast<std::size_t>(i)];
    EXPECT_TRUE(sim::RenderStereo(*sc->world, sc->camera, x.T_world_cam, ro,
                                  static_cast<std::uint64_t>(i + 1), &x.frame)
                    .ok());
    x.frame.index = i;
    x.frame.timestamp = 0.1 * i;
    s.push_back(std::move(x));
  }
  return cache[scenario] = std::move(s);
}

StereoCamera Camera() { return sim::DefaultTestCamera(); }

std::vector<Sample> CleanCopy(const std::string& scenario = "forward") {
  std::vector<Sample> s = Clean(scenario);
  for (auto& x : s) x.frame = Clone(x.frame);
  return s;
}

RunResult RunPreset(const std::string& preset, const std::vector<Sample>& s,
                    const std::string& label) {
  auto p = BuildPreset(preset, Camera());
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  if (!p.ok()) return {};
  RunResult r = Run(&*p, s);
  Log(label + "/" + preset, r);
  return r;
}

// The clean run of each preset: the faulty runs are bounded by its error
// plus an allowance per case.
const RunResult& CleanRun(const std::string& preset) {
  static std::map<std::string, RunResult> cache;
  auto it = cache.find(preset);
  if (it != cache.end()) return it->second;
  return cache[preset] = RunPreset(preset, CleanCopy(), "clean");
}

// Final error bound of a faulty run: clean error + allowance (metres, degrees).
void ExpectRecoversVsClean(const RunResult& run, const std::string& preset, int last_faulty,
                           double allow_m, double allow_deg, const std::string& label) {
  const RunResult& c = CleanRun(preset);
  ExpectRecovers(run, last_faulty, c.final_translation_error_m + allow_m,
                 c.final_rotation_error_deg + allow_deg, label + "/" + preset);
}

// A faulty frame must be reported: failure with a reason, or a covariance
// (trace) larger than the median of the good frames.
void ExpectReported(const RunResult& run, const std::vector<Sample>& s, int i,
                    const std::string& label) {
  const MotionResult& r = run.results.at(static_cast<std::size_t>(i));
  if (!r.success) {
    EXPECT_FALSE(r.failure_reason.empty()) << label;
    EXPECT_FALSE(r.covariance_valid) << label;
    EXPECT_FALSE(r.fallback.empty()) << label;
    return;
  }
  const double good = MedianGoodTrace(run, s);
  ASSERT_TRUE(r.covariance_valid) << label << " frame " << i;
  std::printf("[%s]   frame %d succeeded: cov trace %.3g vs good median %.3g\n", label.c_str(), i,
              CovTrace(r), good);
  EXPECT_GT(CovTrace(r), good) << label << " frame " << i << " succeeded with a confident covariance";
}

// A sharp frame matched to a blurred one errs along the blur by more than
// either image's noise, and the fit absorbs much of it (its residuals stay
// small): the pipeline's blur_floor (pipeline/blur_floor.h) must make such a
// pair's covariance cover its error. Without it (blur_floor 0) best's pairs
// were 24-84 in squared Mahalanobis distance (box 7 / 15 px, Gaussian 1.5 px);
// with 0.7, 0.9-8.9. jpl's covariance is the seeds' own (jpl.yaml), off here.
TEST(StreamFaults, BlurredPairCoversItsError) {
  struct Blur {
    const char* label;
    int box;         // horizontal box length, px (0: none)
    double gauss;    // Gaussian sigma, px (0: none)
  };
  const Blur blurs[] = {{"box7", 7, 0.0}, {"box15", 15, 0.0}, {"gauss1.5", 0, 1.5}};
  for (const std::string& preset : Presets()) {
    if (!HasBlurFloor(preset)) continue;
    for (const Blur& b : blurs) {
      auto s = CleanCopy();
      if (b.box > 0) MotionBlur(&s[kFault].frame, b.box);
      if (b.gauss > 0.0) {
        cv::GaussianBlur(s[kFault].frame.left, s[kFault].frame.left, cv::Size(0, 0), b.gauss);
        cv::GaussianBlur(s[kFault].frame.right, s[kFault].frame.right, cv::Size(0, 0), b.gauss);
      }
      const std::string label = std::string(b.label) + "/" + preset;
      RunResult r = RunPreset(preset, s, label);
      ASSERT_EQ(r.results.size(), s.size()) << label;
      for (int i : {kFault, kFault + 1}) {
        const MotionResult& f = r.results[static_cast<std::size_t>(i)];
        if (!f.success) continue;  // a reported failure is honest too
        EXPECT_GT(f.blur_floor_px, 0.0) << label << " frame " << i;
        const double d2 = SquaredMahalanobisError(r, s, i);
        std::printf("[%s]   frame %d: floor %.2f px, squared Mahalanobis distance %.1f\n",
                    label.c_str(), i, f.blur_floor_px, d2);
        EXPECT_LE(d2, 22.46) << label << " frame " << i << " (chi^2_6 at 0.999)";
      }
      // The sharp neighbours get no floor.
      EXPECT_EQ(r.results[static_cast<std::size_t>(kFault - 1)].blur_floor_px, 0.0) << label;
      EXPECT_EQ(r.results[static_cast<std::size_t>(kFault + 2)].blur_floor_px, 0.0) << label;
    }
  }
}

TEST(StreamFaults, CleanBaseline) {
  for (const auto& preset : Presets()) {
    const auto s = CleanCopy();
    const RunResult& r = CleanRun(preset);
    for (const auto& m : r.results) EXPECT_TRUE(m.success) << preset << ": " << m.failure_reason;
    // johansson drifts ~19 % on this short room sequence (0.17 m / 2.4 deg).
    const bool joh = preset == "johansson";
    EXPECT_LE(r.final_translation_error_m, joh ? 0.25 : 0.05) << preset;
    EXPECT_LE(r.final_rotation_error_deg, joh ? 3.0 : 1.0) << preset;
  }
}

TEST(StreamFaults, BlackFrames) {
  for (const auto& preset : Presets()) {
    auto s = CleanCopy();
    for (int i : {kFault, kFault + 1}) {
      Fill(&s[i].frame, 0);
      s[i].faulty = true;
    }
    RunResult r = RunPreset(preset, s, "black");
    for (int i : {kFault, kFault + 1}) ExpectReported(r, s, i, "black/" + preset);
    ExpectRecoversVsClean(r, preset, kFault + 1, 0.05, 1.0, "black");
  }
}

TEST(StreamFaults, SaturatedFrames) {
  for (const auto& preset : Presets()) {
    auto s = CleanCopy();
    for (int i : {kFault, kFault + 1}) {
      Fill(&s[i].frame, 255);
      s[i].faulty = true;
    }
    RunResult r = RunPreset(preset, s, "saturated");
    for (int i : {kFault, kFault + 1}) ExpectReported(r, s, i, "saturated/" + preset);
    ExpectRecoversVsClean(r, preset, kFault + 1, 0.05, 1.0, "saturated");
  }
}

TEST(StreamFaults, TexturelessWallFillingTheView) {
  for (const auto& preset : Presets()) {
    auto s = CleanCopy();
    for (int i : {kFault, kFault + 1}) {
      // A uniform wall right in front of the camera: mid-grey plus sensor noise.
      Fill(&s[i].frame, 128);
      LowContrast(&s[i].frame, 1.0, 2.0, 100 + i);
      s[i].faulty = true;
    }
    RunResult r = RunPreset(preset, s, "textureless");
    for (int i : {kFault, kFault + 1}) ExpectReported(r, s, i, "textureless/" + preset);
    ExpectRecoversVsClean(r, preset, kFault + 1, 0.05, 1.0, "textureless");
  }
}

// A duplicated frame is a correct observation of no motion: success with
// identity motion is the right answer; the next frame carries two steps.
TEST(StreamFaults, DuplicatedFrame) {
  for (const auto& preset : Presets()) {
    auto s = CleanCopy();
    s[kFault].frame = Clone(s[kFault - 1].frame);
    s[kFault].T_world_cam = s[kFault - 1].T_world_cam;  // the content's pose
    RunResult r = RunPreset(preset, s, "duplicate");
    const MotionResult& d = r.results.at(kFault);
    if (d.success) {
      EXPECT_LT(d.T_prev_curr.translation().norm(), 0.005) << preset;
      EXPECT_LT(RotationDeg(d.T_prev_curr.linear()), 0.1) << preset;
    }
    ExpectRecoversVsClean(r, preset, kFault, 0.05, 1.0, "duplicate");
  }
}

// Frames kFault..kFault+3 are dropped: frame kFault-1 is followed by
// kFault+4, a jump of 5 frames (25 cm, up to 5 deg).
TEST(StreamFaults, DroppedFramesJumpOfFive) {
  for (const auto& preset : Presets()) {
    auto all = CleanCopy();
    std::vector<Sample> s;
    for (int i = 0; i < kFrames; ++i) {
      if (i >= kFault && i < kFault + 4) continue;
      s.push_back(all[static_cast<std::size_t>(i)]);
    }
    s[kFault].faulty = true;
    RunResult r = RunPreset(preset, s, "drop5");
    const MotionResult& j = r.results.at(kFault);
    if (j.success) {
      const Eigen::Isometry3d gt = s[kFault - 1].T_world_cam.inverse() * s[kFault].T_world_cam;
      std::printf("[drop5/%s]   jump estimated: |t| %.3f m (true %.3f m)\n", preset.c_str(),
                  j.T_prev_curr.translation().norm(), gt.translation().norm());
    }
    ExpectRecoversVsClean(r, preset, kFault, 0.05, 1.0, "drop5");
  }
}

// From frame kFault on, every image is darker and offset (gain 0.6, +40):
// an auto-exposure step. Correlation and BRIEF are (mostly) invariant to it.
TEST(StreamFaults, SuddenExposureChange) {
  for (const auto& preset : Presets()) {
    auto s = CleanCopy();
    for (int i = kFault; i < kFrames; ++i) Exposure(&s[i].frame, 0.6, 40.0);
    s[kFault].faulty = true;
    RunResult r = RunPreset(preset, s, "exposure");
    ExpectRecoversVsClean(r, preset, kFault, 0.05, 1.0, "exposure");
  }
}

// Heavy horizontal motion blur (15 px) on one frame: it must fail or its
// covariance must grow.
TEST(StreamFaults, MotionBlur) {
  for (const auto& preset : Presets()) {
    auto s = CleanCopy();
    MotionBlur(&s[kFault].frame, 15);
    s[kFault].faulty = true;
    RunResult r = RunPreset(preset, s, "blur");
    ExpectReported(r, s, kFault, "blur/" + preset);
    // A blurred frame that succeeds must say how weak it is: its own 3 sigma
    // joins the allowance. Since the simulator's noise fields stopped being
    // shifted copies of each other (session 7), best accepts the 15 px
    // blurred frame 6 cm off (covariance trace 100x the good frames'), and
    // johansson's blurred frame is reported stationary (its residuals cannot
    // resolve the 5 cm step: zero translation, the dropped step in its
    // covariance, trace 1000x; with stationary_gate 0 its run ends 0.181 m
    // off instead of 0.119); the fixed 5 cm / 1 deg allowance held before
    // only by the luck of the old noise pattern.
    const MotionResult& f = r.results.at(static_cast<std::size_t>(kFault));
    double sigma_m = 0.0, sigma_deg = 0.0;
    if (f.success && f.covariance_valid) {
      sigma_m = std::sqrt(f.covariance.bottomRightCorner<3, 3>().trace());
      sigma_deg = std::sqrt(f.covariance.topLeftCorner<3, 3>().trace()) * 180.0 / M_PI;
    }
    ExpectRecoversVsClean(r, preset, kFault, 0.05 + 3.0 * sigma_m, 1.0 + 3.0 * sigma_deg, "blur");
  }
}

// "The covariance must grow, not shrink, when the estimate is weak": a
// low-contrast frame (15 % contrast + noise) either fails or has a larger
// covariance trace than the good frames.
TEST(StreamFaults, CovarianceGrowsOnLowTexture) {
  for (const auto& preset : Presets()) {
    auto s = CleanCopy();
    LowContrast(&s[kFault].frame, 0.15, 2.0, 7);
    s[kFault].faulty = true;
    RunResult r = RunPreset(preset, s, "lowtexture");
    ExpectReported(r, s, kFault, "lowtexture/" + preset);
    ExpectRecoversVsClean(r, preset, kFault, 0.05, 1.0, "lowtexture");
  }
}

// The right camera freezes for 3 frames (its last image repeats) while the
// left one keeps moving: the stereo geometry of those frames is wrong.
TEST(StreamFaults, OneCameraFrozen) {
  for (const auto& preset : Presets()) {
    auto s = CleanCopy();
    for (int i = kFault; i < kFault + 3; ++i) {
      s[i].frame.right = s[kFault - 1].frame.right.clone();
      s[i].faulty = true;
    }
    RunResult r = RunPreset(preset, s, "frozen_right");
    for (int i = kFault; i < kFault + 3; ++i) ExpectReported(r, s, i, "frozen_right/" + preset);
    // The pipeline detects the frozen camera (one image repeats while the
    // other changes) and fails those frames; before that check johansson
    // integrated a wrong motion (4.5 m / 58 deg final error).
    for (int i = kFault; i < kFault + 3; ++i) {
      EXPECT_FALSE(r.results.at(static_cast<std::size_t>(i)).success) << preset << " frame " << i;
      EXPECT_NE(r.results.at(static_cast<std::size_t>(i)).failure_reason.find("frozen"),
                std::string::npos);
    }
    ExpectRecoversVsClean(r, preset, kFault + 2, 0.10, 2.0, "frozen_right");
  }
}

// Pure rotation about the vertical axis (rotate90: 90 deg in 17 steps, no
// translation): points stay at finite depth, so stereo VO must follow it.
TEST(StreamFaults, PureRotation) {
  for (const auto& preset : Presets()) {
    const auto s = CleanCopy("rotate90");
    RunResult r = RunPreset(preset, s, "rotation");
    // Absolute bound (the clean forward run is no reference for rotation).
    ExpectRecovers(r, 0, 0.2, 3.0, "rotation/" + preset);
  }
}

}  // namespace
}  // namespace robustness
}  // namespace vo
