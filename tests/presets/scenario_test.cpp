// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Issue 12: every preset on a short, hard piece of each issue-12 scenario
// (seed 2; the 300-frame runs over seeds 1-3 are in docs/results.md). The
// piece is found from the ground truth, so it holds the hard part whatever
// the seed draws:
//   town            the first 90-degree corner, 5 frames before its onset to
//                   5 after its end (the rate switches on and off in a frame);
//   town_nuisance   the same with 4 DN noise, +-15 % gain per frame, 3 px blur;
//   highway         the first 40 frames (2.6-2.9 m per frame, a lane change);
//   rover           the first point turn (5-10 deg per frame in place), +-4;
//   handheld        40 frames from 10 before the first 4.5 deg/frame rotation;
//   town_stop       the first stop: 6 frames before the first frame whose true
//                   step is under 1 mm to 8 after (the car stands while its
//                   body pitches by 0.01-0.2 deg per frame; session 11).
// Bounds (issue 12): no frame reports success with a rotation error over 1
// deg or a translation error over 10 % of its true step (the step floored at
// 5 cm: a standing camera has no step to take a share of); at most 1 % of
// the frames fail (here: none); never more than 3 failures in a row.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/presets.h"
#include "vo/geometry/so3.h"
#include "vo/pipeline.h"
#include "vo/sim/trajectories.h"
#include "vo/sim/world.h"

namespace vo {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr std::uint64_t kSeed = 2;

struct Case {
  const char* preset;
  const char* scenario;
  /// Non-empty: a known open gap (docs/results.md); the piece still runs and
  /// prints its figures, and the test is skipped with this reason.
  const char* open_gap;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.preset << "/" << c.scenario; }

std::string Name(const ::testing::TestParamInfo<Case>& info) {
  return std::string(info.param.preset) + "_" + info.param.scenario;
}

double RotationRateDeg(const sim::Poses& T, int i) {
  return RotationAngle((T[static_cast<std::size_t>(i - 1)].inverse() * T[static_cast<std::size_t>(i)])
                           .linear()) / kDeg;
}

// Frame k of the scenario, rendered and stamped as frame k - first of a piece.
Status RenderPieceFrame(const sim::Scenario& sc, int k, int first, const sim::RenderOptions& ro,
                        std::uint64_t seed, StereoFrame* f) {
  VO_RETURN_IF_ERROR(sim::RenderStereo(*sc.world, sc.camera,
                                       sc.T_world_cam[static_cast<std::size_t>(k)], ro,
                                       seed * 1000003ull + static_cast<std::uint64_t>(k), f));
  f->index = k - first;
  f->timestamp = sc.frame_interval_s * (k - first);
  return OkStatus();
}

// [first, last] frames of the first stop (header); false without one.
bool FindStop(const sim::Poses& T, int* first, int* last) {
  const int n = static_cast<int>(T.size());
  for (int i = 1; i < n; ++i) {
    const double step = (T[static_cast<std::size_t>(i - 1)].inverse() * T[static_cast<std::size_t>(i)])
                            .translation().norm();
    if (step < 1e-3) {
      *first = std::max(0, i - 6);
      *last = std::min(n - 1, i + 8);
      return true;
    }
  }
  return false;
}

// [first, last] frames of the piece (header).
void FindPiece(const std::string& base, const sim::Poses& T, int* first, int* last) {
  const int n = static_cast<int>(T.size());
  auto first_above = [&](double deg, int from) {
    for (int i = std::max(1, from); i < n; ++i) {
      if (RotationRateDeg(T, i) > deg) return i;
    }
    return -1;
  };
  auto first_below = [&](double deg, int from) {
    for (int i = from; i < n; ++i) {
      if (RotationRateDeg(T, i) < deg) return i;
    }
    return n - 1;
  };
  *first = 0;
  *last = std::min(n - 1, 39);
  if (base == "town" || base == "rover") {
    const int onset = first_above(base == "town" ? 2.0 : 3.0, 1);
    if (onset < 0) return;
    const int margin = base == "town" ? 5 : 4;
    *first = std::max(0, onset - 1 - margin);
    *last = std::min(n - 1, first_below(0.5, onset) + margin);
  } else if (base == "handheld") {
    const int fast = first_above(4.0, 1);
    *first = std::max(0, fast - 10);
    *last = std::min(n - 1, *first + 39);
  }
}

class ScenarioPiece : public ::testing::TestWithParam<Case> {};

TEST_P(ScenarioPiece, NoConfidentWrongMotionAndRecovers) {
  const Case& c = GetParam();
  std::string base = c.scenario;
  const bool nuisance = base.size() > 9 && base.substr(base.size() - 9) == "_nuisance";
  if (nuisance) base = base.substr(0, base.size() - 9);
  const bool stop = base.size() > 5 && base.substr(base.size() - 5) == "_stop";
  if (stop) base = base.substr(0, base.size() - 5);
  auto sc = sim::MakeScenario(base, 300, kSeed);
  ASSERT_TRUE(sc.ok()) << sc.status().ToString();
  int first = 0, last = 0;
  if (stop) {
    ASSERT_TRUE(FindStop(sc->T_world_cam, &first, &last)) << base << " has no stop";
  } else {
    FindPiece(base, sc->T_world_cam, &first, &last);
  }
  ASSERT_GT(last - first, 10);

  auto pipe = testing::BuildPreset(c.preset, sc->camera);
  ASSERT_TRUE(pipe.ok()) << pipe.status().ToString();

  sim::RenderOptions ro;
  if (nuisance) {
    ro.noise_sigma = 4.0;
    ro.blur_sigma = 3.0;
    ro.gain_jitter = 0.15;
  }
  int failed = 0, run = 0, max_run = 0, wrong = 0;
  double worst_rot = 0.0, worst_trans_pct = 0.0;
  std::string first_wrong;
  for (int k = first; k <= last; ++k) {
    StereoFrame f;
    ASSERT_TRUE(RenderPieceFrame(*sc, k, first, ro, kSeed, &f).ok());
    auto r = pipe->Process(f);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    if (k == first) continue;
    if (!r->success) {
      ++failed;
      max_run = std::max(max_run, ++run);
      continue;
    }
    run = 0;
    const Eigen::Isometry3d T_true =
        sc->T_world_cam[static_cast<std::size_t>(k - 1)].inverse() * sc->T_world_cam[static_cast<std::size_t>(k)];
    const Eigen::Isometry3d D = T_true.inverse() * r->T_prev_curr;
    const double rot = RotationAngle(D.linear()) / kDeg;
    const double step = std::max(0.05, T_true.translation().norm());
    const double trans_pct = 100.0 * D.translation().norm() / step;
    worst_rot = std::max(worst_rot, rot);
    worst_trans_pct = std::max(worst_trans_pct, trans_pct);
    if (rot > 1.0 || trans_pct > 10.0) {
      if (wrong++ == 0) {
        char buf[160];
        std::snprintf(buf, sizeof(buf), "frame %d (piece %d): rotation error %.2f deg, translation %.1f %% of step, %d inliers",
                      k, k - first, rot, trans_pct, r->num_inliers);
        first_wrong = buf;
      }
    }
  }
  const int motions = last - first;
  std::printf("[%s/%s seed %llu frames %d-%d] failed %d (max %d in a row), wrong successes %d, "
              "worst rotation %.3f deg, worst translation %.1f %% of step\n",
              c.preset, c.scenario, static_cast<unsigned long long>(kSeed), first, last, failed,
              max_run, wrong, worst_rot, worst_trans_pct);
  if (c.open_gap[0] != '\0') GTEST_SKIP() << "open gap (docs/results.md): " << c.open_gap;
  EXPECT_EQ(wrong, 0) << first_wrong;
  EXPECT_LE(failed, static_cast<int>(0.01 * motions));
  EXPECT_LE(max_run, 3);
}

// pipeline.stationary_points (session 11): best on town seed 3's first stop
// (the car stands 6 frames while its body pitches 0.21 -> 0.015 deg per
// frame). On "fit" best's post-fit rigidity test keeps the points that agree
// with the fitted 5-7 mm translation and the stationary test then finds it
// significant (measured on this piece: every standing frame after the first
// reported moving by > 1 mm on "fit", none on "before_fit"); on "before_fit"
// at most one may be.
// disparity_offset_deadband (session 23): the synthetic worlds have no
// disparity offset, but without the band ml's running estimate settles on
// -0.02..-0.03 px of structure-dependent disparity error and stretches the
// path. best on clean town seed 1, the first 120 frames, path length over the
// true one: +0.064 % with best.yaml's 0.1 px band, +0.114 % without it
// (measured; docs/results.md "Session 23").
TEST(OffsetDeadband, KeepsTheTownsScale) {
  constexpr std::uint64_t seed = 1;
  constexpr int frames = 120;
  auto sc = sim::MakeScenario("town", 300, seed);
  ASSERT_TRUE(sc.ok()) << sc.status().ToString();
  const std::string yaml = testing::PresetText("best");
  std::string without = yaml;
  ASSERT_TRUE(testing::ReplaceFirst(&without, "disparity_offset_deadband: 0.1",
                                    "disparity_offset_deadband: 0"));
  double stretch[2] = {0.0, 0.0};
  for (int variant = 0; variant < 2; ++variant) {
    auto root = ConfigNode::LoadString(variant == 0 ? yaml : without, "best.yaml (test)");
    ASSERT_TRUE(root.ok()) << root.status().ToString();
    auto pipe = testing::BuildFromConfig(*root, sc->camera);
    ASSERT_TRUE(pipe.ok()) << pipe.status().ToString();
    double est = 0.0, truth = 0.0;
    for (int k = 0; k < frames; ++k) {
      StereoFrame f;
      ASSERT_TRUE(RenderPieceFrame(*sc, k, 0, sim::RenderOptions(), seed, &f).ok());
      auto r = pipe->Process(f);
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      if (k == 0) continue;
      ASSERT_TRUE(r->success) << "frame " << k << ": " << r->failure_reason;
      est += r->T_prev_curr.translation().norm();
      truth += (sc->T_world_cam[static_cast<std::size_t>(k - 1)].inverse() *
                sc->T_world_cam[static_cast<std::size_t>(k)]).translation().norm();
    }
    stretch[variant] = 100.0 * (est / truth - 1.0);
  }
  std::printf("[best town seed 1 frames 0-%d] path length error: deadband 0.1 px %+.3f %%, "
              "none %+.3f %%\n", frames - 1, stretch[0], stretch[1]);
  EXPECT_LT(std::abs(stretch[0]), 0.09);
  EXPECT_GT(stretch[1], stretch[0] + 0.03);
}

TEST(StationaryPoints, BeforeFitReportsTheStandingFramesOfAStop) {
  constexpr std::uint64_t seed = 3;
  auto sc = sim::MakeScenario("town", 300, seed);
  ASSERT_TRUE(sc.ok()) << sc.status().ToString();
  int first = 0, last = 0;
  ASSERT_TRUE(FindStop(sc->T_world_cam, &first, &last));
  std::string yaml = testing::PresetText("best");
  // Measured without the tracker's slow_refine (session 15), which re-measures
  // these frames by Lucas-Kanade: with it "fit" reports 3 standing frames
  // moving instead of 6, and "before_fit" 3 instead of 1 (the finer matches
  // make the F test see the common error that remains).
  ASSERT_TRUE(testing::ReplaceFirst(&yaml, "slow_refine: lk", "slow_refine: none"));
  const std::size_t at = yaml.find("pipeline:\n");
  ASSERT_NE(at, std::string::npos);
  int moving_when_standing[2] = {0, 0};
  for (int variant = 0; variant < 2; ++variant) {
    std::string y = yaml;
    if (variant == 1) y.insert(at + 10, "  stationary_points: before_fit\n");
    auto root = ConfigNode::LoadString(y, "best.yaml (test)");
    ASSERT_TRUE(root.ok()) << root.status().ToString();
    auto pipe = testing::BuildFromConfig(*root, sc->camera);
    ASSERT_TRUE(pipe.ok()) << pipe.status().ToString();
    for (int k = first; k <= last; ++k) {
      StereoFrame f;
      ASSERT_TRUE(RenderPieceFrame(*sc, k, first, sim::RenderOptions(), seed, &f).ok());
      auto r = pipe->Process(f);
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      if (k == first || !r->success) continue;
      const double step = (sc->T_world_cam[static_cast<std::size_t>(k - 1)].inverse() *
                           sc->T_world_cam[static_cast<std::size_t>(k)]).translation().norm();
      if (step < 1e-3 && r->T_prev_curr.translation().norm() > 1e-3) ++moving_when_standing[variant];
    }
  }
  std::printf("[best town seed 3 frames %d-%d] standing frames reported moving by > 1 mm: "
              "stationary_points fit %d, before_fit %d\n",
              first, last, moving_when_standing[0], moving_when_standing[1]);
  EXPECT_LE(moving_when_standing[1], 1);
}

INSTANTIATE_TEST_SUITE_P(
    Issue12, ScenarioPiece,
    ::testing::Values(Case{"best", "town", ""}, Case{"best", "town_nuisance", ""},  // 1 wrong success (23 %) before session 22's 19 px patches
                      Case{"best", "highway", ""}, Case{"best", "rover", ""},
                      Case{"best", "handheld", ""}, Case{"jpl", "town", ""},
                      Case{"jpl", "town_nuisance", ""}, Case{"jpl", "highway", ""},
                      Case{"jpl", "rover", ""}, Case{"jpl", "handheld", ""},
                      Case{"johansson", "town", ""}, Case{"johansson", "town_nuisance", ""},  // 1 wrong success (10.1 %) before session 22's 19 px temporal patch
                      Case{"johansson", "highway", ""}, Case{"johansson", "rover", ""},
                      Case{"johansson", "handheld", ""},  // open gap until session 10's pixel residual
                      Case{"best", "town_stop", ""},  // 6.0 mm on the braking frame before session 15's slow_refine
                      Case{"jpl", "town_stop", ""},
                      Case{"johansson", "town_stop", ""}),  // 5.4 mm before slow_refine
    Name);

}  // namespace
}  // namespace vo
