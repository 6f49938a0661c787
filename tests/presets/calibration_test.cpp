// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Issue 16: best's motion covariance is calibrated on a piece it was not
// tuned on. 120 frames of the town scenario (seed 3, which contains the first
// corners and a stop; best's rejection was tuned on seed 1), rendered at 2 DN:
// the mean motion NEES over the success frames (chi^2_6: 6) and the share of
// success frames beyond 5 sigma on some axis.
// Measured (2026-12-18): 7.28, 0 of 119 frames beyond 5 sigma; the session-7
// best.yaml (no post-fit Mahalanobis rejection) gives 17.99 and 10 frames
// beyond 5 sigma here and fails (docs/results.md "Session 8").
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "support/presets.h"
#include "vo/geometry/so3.h"
#include "vo/pipeline.h"
#include "vo/sim/world.h"

namespace vo {
namespace {

TEST(Calibration, BestMotionNeesOnAnUntunedTownPieceAt2DN) {
  constexpr int kFrames = 120;
  constexpr std::uint64_t kSeed = 3;
  auto sc = sim::MakeScenario("town", kFrames, kSeed);
  ASSERT_TRUE(sc.ok()) << sc.status().ToString();
  auto pipe = testing::BuildPreset("best", sc->camera);
  ASSERT_TRUE(pipe.ok()) << pipe.status().ToString();
  sim::RenderOptions ro;
  ro.noise_sigma = 2.0;
  double sum = 0.0;
  int frames = 0, beyond5 = 0, failed = 0;
  for (int k = 0; k < kFrames; ++k) {
    StereoFrame f;
    ASSERT_TRUE(sim::RenderStereo(*sc->world, sc->camera, sc->T_world_cam[static_cast<std::size_t>(k)],
                                  ro, kSeed * 1000003ull + static_cast<std::uint64_t>(k), &f)
                    .ok());
    f.index = k;
    f.timestamp = sc->frame_interval_s * k;
    auto r = pipe->Process(f);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    if (k == 0) continue;
    if (!r->success || !r->covariance_valid) {
      ++failed;
      continue;
    }
    const Eigen::Isometry3d T_true = sc->T_world_cam[static_cast<std::size_t>(k - 1)].inverse() *
                                     sc->T_world_cam[static_cast<std::size_t>(k)];
    const Vector6d d = RightPerturbationError(r->T_prev_curr, T_true);
    sum += d.dot(r->covariance.ldlt().solve(d));
    bool b5 = false;
    for (int a = 0; a < 6; ++a) b5 |= std::abs(d[a]) > 5.0 * std::sqrt(r->covariance(a, a));
    beyond5 += b5;
    ++frames;
  }
  ASSERT_GT(frames, 0);
  const double mean = sum / frames;
  std::printf("[calibration] best, town seed %llu, %d frames at 2 DN: mean motion NEES %.2f over "
              "%d success frames (%d failed), %d beyond 5 sigma on some axis\n",
              static_cast<unsigned long long>(kSeed), kFrames, mean, frames, failed, beyond5);
  // The 95 % band of the mean of ~120 chi^2_6 values is about 5.4-6.6; the
  // 300-frame runs land at 4.8-8.0 (slightly conservative on clean images,
  // slightly optimistic at 5 DN), so the bound allows that spread.
  EXPECT_GT(mean, 4.0);
  EXPECT_LT(mean, 9.0);
  EXPECT_LE(beyond5, 1);
  EXPECT_EQ(failed, 0);
}

}  // namespace
}  // namespace vo
