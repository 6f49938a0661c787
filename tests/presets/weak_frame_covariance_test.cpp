// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Issue 16: a weak frame reports a larger covariance than its neighbours.
// One fault per kind is injected into frame kFault of a rendered drive (1 DN
// noise); the factor is the frame's translation 1-sigma (sqrt of the trace of
// the translation block) over the median of frames kFault-6..kFault-2 and
// kFault+3..kFault+7 (the frames right after a fault track from it).
// Measured (2026-12-19, session 11, johansson with ml as its fit): blur
// sigma 2 px: best x4.56 translation / x6.55 rotation (28 inliers against
// 363), johansson x10.93 / x15.76 (16 vs 259); only the left sixth textured:
// best x21.7 / x37.0, johansson x17.4 / x29.6.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "support/presets.h"
#include "vo/geometry/so3.h"
#include "vo/pipeline.h"
#include "vo/sim/trajectories.h"
#include "vo/sim/world.h"

namespace vo {
namespace {

constexpr int kFrames = 24, kFault = 12;

double TranslationSigma(const MotionResult& r) {
  return r.covariance_valid ? std::sqrt(r.covariance.bottomRightCorner<3, 3>().trace()) : NAN;
}
double RotationSigma(const MotionResult& r) {
  return r.covariance_valid ? std::sqrt(r.covariance.topLeftCorner<3, 3>().trace()) : NAN;
}

struct Factor {
  double translation = NAN, rotation = NAN;
  bool fault_success = false;
  int fault_inliers = 0, median_inliers = 0;
};

double MedianOf(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Runs `preset` over the drive with `fault` applied to frame kFault.
Factor Measure(const std::string& preset, const std::function<void(StereoFrame*)>& fault) {
  Factor f;
  auto sc = sim::MakeScenario("drive", kFrames, 4);
  if (!sc.ok()) return f;
  auto p = testing::BuildPreset(preset, sc->camera);
  if (!p.ok()) return f;
  sim::RenderOptions ro;
  ro.noise_sigma = 1.0;
  std::vector<MotionResult> results;
  for (int i = 0; i < kFrames; ++i) {
    StereoFrame frame;
    if (!sim::RenderStereo(*sc->world, sc->camera, sc->T_world_cam[static_cast<std::size_t>(i)], ro,
                           1000003ull * 4 + static_cast<std::uint64_t>(i), &frame)
             .ok()) {
      return f;
    }
    frame.index = i;
    frame.timestamp = 0.1 * i;
    if (i == kFault) fault(&frame);
    auto r = p->Process(frame);
    if (!r.ok()) return f;
    results.push_back(*r);
  }
  std::vector<double> t, rot, inl;
  for (int i : {kFault - 6, kFault - 5, kFault - 4, kFault - 3, kFault - 2, kFault + 3, kFault + 4,
                kFault + 5, kFault + 6, kFault + 7}) {
    const MotionResult& r = results[static_cast<std::size_t>(i)];
    if (!r.success) continue;
    t.push_back(TranslationSigma(r));
    rot.push_back(RotationSigma(r));
    inl.push_back(r.num_inliers);
  }
  if (t.size() < 6) return f;
  const MotionResult& w = results[kFault];
  f.fault_success = w.success;
  f.fault_inliers = w.num_inliers;
  f.median_inliers = static_cast<int>(MedianOf(inl));
  f.translation = TranslationSigma(w) / MedianOf(t);
  f.rotation = RotationSigma(w) / MedianOf(rot);
  return f;
}

struct Fault {
  const char* name;
  std::function<void(StereoFrame*)> apply;
};

std::vector<Fault> Faults() {
  return {
      {"blur", [](StereoFrame* f) {
         cv::GaussianBlur(f->left, f->left, cv::Size(0, 0), 2.0);
         cv::GaussianBlur(f->right, f->right, cv::Size(0, 0), 2.0);
       }},
      {"few_features", [](StereoFrame* f) {
         // Only the left sixth of both images keeps its texture.
         const int keep = f->left.cols / 6;
         f->left.colRange(keep, f->left.cols).setTo(128);
         f->right.colRange(keep, f->right.cols).setTo(128);
       }},
  };
}

class WeakFrame : public ::testing::TestWithParam<const char*> {};

TEST_P(WeakFrame, ReportsALargerCovarianceThanItsNeighbours) {
  const std::string preset = GetParam();
  for (const Fault& fault : Faults()) {
    const Factor f = Measure(preset, fault.apply);
    std::printf("%s %s: success %d, inliers %d (neighbours %d), translation sigma x%.2f, rotation "
                "sigma x%.2f\n",
                preset.c_str(), fault.name, f.fault_success, f.fault_inliers, f.median_inliers,
                f.translation, f.rotation);
    RecordProperty(preset + "_" + fault.name + "_translation_factor", std::to_string(f.translation));
    if (!f.fault_success) continue;  // a failed frame reports the fallback's spread instead
    EXPECT_GT(f.translation, 1.5) << preset << " " << fault.name;
    EXPECT_GT(f.rotation, 1.5) << preset << " " << fault.name;
  }
}

// jpl is not here: its faithful covariance does not grow with the residuals
// (blur: 34 inliers against 52, translation sigma x1.26, rotation x1.21; the
// few-features frame fails), issue 16's "jpl honest option" is still open.
INSTANTIATE_TEST_SUITE_P(Presets, WeakFrame, ::testing::Values("best", "johansson"));

// A corner onset is not a weak frame for these presets (session 26): the
// acquisition keeps its matches, and what matters is that the onset's
// covariance covers its error. Clean town seed 2, 300-frame battery
// (/tmp/s26/onset.py): onset frames' (|yaw-rate change| > 1 deg/frame)
// squared Mahalanobis error mean 7.4 (best) / 7.4 (johansson) against 6.0 /
// 6.1 on the other frames, max 11.9; rotation sigma over the median of
// frames k-6..k-2: turn-in 1.15-1.45x, turn-out 0.77-1.00x. Seeds 1 and 3:
// means 5.0 / 3.6 (best), max 14.7. Here the first 110 frames (onsets at 35,
// 57, 85, 105): each within chi^2_6's 0.999 point.
class CornerOnset : public ::testing::TestWithParam<const char*> {};

TEST_P(CornerOnset, TheOnsetsErrorIsWithinItsCovariance) {
  const std::string preset = GetParam();
  auto sc = sim::MakeScenario("town", 300, 2);
  ASSERT_TRUE(sc.ok()) << sc.status().ToString();
  auto p = testing::BuildPreset(preset, sc->camera);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  const sim::Poses& T = sc->T_world_cam;
  auto yaw_rate = [&](int k) {
    return Eigen::AngleAxisd((T[static_cast<std::size_t>(k - 1)].inverse() *
                              T[static_cast<std::size_t>(k)]).linear()).angle() * 180.0 / M_PI;
  };
  int onsets = 0;
  for (int k = 0; k < 110; ++k) {
    StereoFrame frame;
    ASSERT_TRUE(sim::RenderStereo(*sc->world, sc->camera, T[static_cast<std::size_t>(k)],
                                  sim::RenderOptions(), 2 * 1000003ull + static_cast<std::uint64_t>(k),
                                  &frame).ok());
    frame.index = k;
    frame.timestamp = sc->frame_interval_s * k;
    auto r = p->Process(frame);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    if (k < 2 || std::abs(yaw_rate(k) - yaw_rate(k - 1)) <= 1.0) continue;
    ++onsets;
    ASSERT_TRUE(r->success) << preset << " onset frame " << k << ": " << r->failure_reason;
    const Eigen::Isometry3d gt = T[static_cast<std::size_t>(k - 1)].inverse() * T[static_cast<std::size_t>(k)];
    const Vector6d e = RightPerturbationError(r->T_prev_curr, gt);
    const double d2 = e.dot(r->covariance.ldlt().solve(e));
    std::printf("%s onset frame %d: yaw rate %.2f -> %.2f deg, %d inliers, squared Mahalanobis "
                "error %.1f\n", preset.c_str(), k, yaw_rate(k - 1), yaw_rate(k), r->num_inliers, d2);
    EXPECT_LE(d2, 22.46) << preset << " onset frame " << k;
  }
  EXPECT_EQ(onsets, 4);
}

INSTANTIATE_TEST_SUITE_P(Presets, CornerOnset, ::testing::Values("best", "johansson"));

}  // namespace
}  // namespace vo
