// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Issue 12, per tracker: at the onset of a corner the prediction is wrong by
// the whole turn. A 5 deg yaw step (plus 0.8 m forward) on the synthetic
// street, predicted as zero motion with the pipeline's zero-motion spread
// (0.1 rad, 1.5 m; motion_predictor.cpp), must still give at least 80 % of
// the correct matches that the exact prediction (with the constant-velocity
// spread 0.05 rad, 0.5 m) gives. Correct: the matched current position is
// within 3 px of the previous stereo point moved by the true motion.
#include <cstdio>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "vo/detector/fast_grid.h"
#include "vo/detector/forstner.h"
#include "vo/frame_state.h"
#include "vo/sim/world.h"
#include "vo/stereo_matcher/brief_stereo.h"
#include "vo/stereo_matcher/pyramid_correlation.h"
#include "vo/tracker/brief_temporal.h"
#include "vo/tracker/predicted_correlation.h"

namespace vo {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Stages {
  std::unique_ptr<Detector> detector;
  std::unique_ptr<StereoMatcher> matcher;
  std::unique_ptr<Tracker> tracker;
};

Matrix6d Spread(double r, double t) {
  Matrix6d S = Matrix6d::Zero();
  S.diagonal() << r * r, r * r, r * r, t * t, t * t, t * t;
  return S;
}

class CornerOnset : public ::testing::Test {
 protected:
  void SetUp() override {
    auto sc = sim::MakeScenario("drive", 12);
    ASSERT_TRUE(sc.ok()) << sc.status().ToString();
    scenario_ = std::make_unique<sim::Scenario>(std::move(*sc));
    T_true_.setIdentity();
    T_true_.linear() = Eigen::AngleAxisd(5.0 * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
    T_true_.translation() = Eigen::Vector3d(0.0, 0.0, 0.8);
    const Eigen::Isometry3d T0 = scenario_->T_world_cam[10];
    ASSERT_TRUE(sim::RenderStereo(*scenario_->world, scenario_->camera, T0, {}, 1, &f0_).ok());
    ASSERT_TRUE(
        sim::RenderStereo(*scenario_->world, scenario_->camera, T0 * T_true_, {}, 2, &f1_).ok());
  }

  // Fills a frame's pyramids and, with `stereo`, its stereo features.
  void MakeFrame(Stages& s, const StereoFrame& f, bool stereo, FrameState* st) {
    int levels = std::max({1, s.detector->RequiredPyramidLevels(), s.matcher->RequiredPyramidLevels(),
                           s.tracker->RequiredPyramidLevels()});
    BuildPyramid(f.left, levels, &st->left_pyramid);
    BuildPyramid(f.right, levels, &st->right_pyramid);
    if (!stereo) return;
    ASSERT_TRUE(s.detector->Detect(st->left_pyramid, ImageSide::kLeft, {}, &st->left_features).ok());
    if (s.matcher->NeedsRightFeatures()) {
      ASSERT_TRUE(
          s.detector->Detect(st->right_pyramid, ImageSide::kRight, {}, &st->right_features).ok());
    }
    ASSERT_TRUE(s.matcher->Match(*st, scenario_->camera, st->left_features, &st->stereo).ok());
  }

  // Correct matches of `s.tracker` under the given prediction.
  int CorrectMatches(Stages& s, const FrameState& prev, const FrameState& curr,
                     const Eigen::Isometry3d& predicted, const Matrix6d& spread,
                     PredictionSource source) {
    TrackingInput in;
    in.prev = &prev;
    in.curr = &curr;
    in.camera = &scenario_->camera;
    in.T_prev_curr_predicted = predicted;
    in.prediction_covariance = spread;
    in.prediction_source = source;
    TrackingOutput out;
    EXPECT_TRUE(s.tracker->Track(in, &out).ok());
    const StereoCamera& cam = scenario_->camera;
    const Eigen::Isometry3d T_curr_prev = T_true_.inverse();
    int correct = 0;
    for (std::size_t k = 0; k < out.matches.size(); ++k) {
      const StereoFeature& p = prev.stereo[static_cast<std::size_t>(out.matches[k].prev)];
      const Eigen::Vector3d q = T_curr_prev * p.p_cam;
      if (q.z() <= 0.0) continue;
      const Eigen::Vector2d uv = s.tracker->mode() == TrackerMode::kTrackIntoLeft
                                     ? out.curr_left[k].uv
                                     : curr.stereo[static_cast<std::size_t>(out.matches[k].curr)].left.uv;
      if ((uv - cam.ProjectLeft(q)).norm() <= 3.0) ++correct;
    }
    return correct;
  }

  void Check(Stages s, const char* name) {
    FrameState prev, curr;
    MakeFrame(s, f0_, true, &prev);
    MakeFrame(s, f1_, s.tracker->mode() == TrackerMode::kMatchStereoFeatures, &curr);
    const int exact = CorrectMatches(s, prev, curr, T_true_, Spread(0.05, 0.5),
                                     PredictionSource::kConstantVelocity);
    const int zero = CorrectMatches(s, prev, curr, Eigen::Isometry3d::Identity(), Spread(0.1, 1.5),
                                    PredictionSource::kZeroMotion);
    std::printf("[%s] 5 deg yaw step: %zu previous features, correct matches exact %d, zero-motion %d (%.0f %%)\n",
                name, prev.stereo.size(), exact, zero, exact > 0 ? 100.0 * zero / exact : 0.0);
    EXPECT_GE(exact, 40) << name;
    EXPECT_GE(zero, 0.8 * exact) << name;
  }

  std::unique_ptr<sim::Scenario> scenario_;
  Eigen::Isometry3d T_true_;
  StereoFrame f0_, f1_;
};

TEST_F(CornerOnset, BriefTemporalAsInJohanssonYaml) {
  FastGridOptions fo;
  fo.target_per_cell = 25;
  BriefStereoOptions so;
  BriefTemporalOptions to;
  to.box_sigma_multiplier = 1.0;  // as configs/johansson.yaml
  Stages s;
  auto d = MakeFastGridDetector(fo);
  auto m = MakeBriefStereoMatcher(so);
  auto t = MakeBriefTemporalTracker(to);
  ASSERT_TRUE(d.ok() && m.ok() && t.ok());
  s.detector = std::move(*d);
  s.matcher = std::move(*m);
  s.tracker = std::move(*t);
  Check(std::move(s), "brief_temporal");
}

TEST_F(CornerOnset, PredictedCorrelationAsInJplYaml) {
  ForstnerOptions fo;
  fo.grid_rows = 10;
  fo.grid_cols = 10;
  fo.max_features = 200;
  PyramidCorrelationOptions so;
  so.levels = {1, 0};
  PredictedCorrelationOptions to;  // max_search_half 128 (64 before issue 12: 55 %)
  Stages s;
  auto d = MakeForstnerDetector(fo);
  auto m = MakePyramidCorrelationMatcher(so);
  auto t = MakePredictedCorrelationTracker(to);
  ASSERT_TRUE(d.ok() && m.ok() && t.ok());
  s.detector = std::move(*d);
  s.matcher = std::move(*m);
  s.tracker = std::move(*t);
  Check(std::move(s), "predicted_correlation");
}

}  // namespace
}  // namespace vo
