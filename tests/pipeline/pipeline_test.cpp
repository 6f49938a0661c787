// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/pipeline.h"

#include <gtest/gtest.h>

#include <set>

#include "support/shifted_plane.h"
#include "support/test_stages.h"
#include "vo/registry.h"

namespace vo {
namespace {

using testing::ShiftedPlane;

struct CornersOptions {
  int max_corners = 300;
  template <class V>
  void ForEachField(V& v) { v("max_corners", max_corners); }
  Status Validate() const {
    VO_VALIDATE(max_corners >= 10 && max_corners <= 5000, "max_corners", max_corners);
    return OkStatus();
  }
};

// Registers the test stages once under names a config can use.
void RegisterTestStages() {
  static bool done = false;
  if (done) return;
  done = true;
  ASSERT_TRUE(Registry<Detector>::Register(
                  "test_gftt", OptionsFactory<Detector, CornersOptions>(
                                   [](const CornersOptions& o) -> StatusOr<std::unique_ptr<Detector>> {
                                     return std::unique_ptr<Detector>(
                                         std::make_unique<testing::GfttTestDetector>(o.max_corners));
                                   }))
                  .ok());
  ASSERT_TRUE(Registry<StereoMatcher>::Register(
                  "test_lk_stereo",
                  [](const ConfigNode&) -> StatusOr<std::unique_ptr<StereoMatcher>> {
                    return std::unique_ptr<StereoMatcher>(std::make_unique<testing::LkTestStereoMatcher>());
                  })
                  .ok());
  ASSERT_TRUE(Registry<Tracker>::Register(
                  "test_lk_tracker",
                  [](const ConfigNode&) -> StatusOr<std::unique_ptr<Tracker>> {
                    return std::unique_ptr<Tracker>(std::make_unique<testing::LkTestTracker>());
                  })
                  .ok());
  ASSERT_TRUE(Registry<MotionSolver>::Register(
                  "test_kabsch",
                  [](const ConfigNode&) -> StatusOr<std::unique_ptr<MotionSolver>> {
                    return std::unique_ptr<MotionSolver>(std::make_unique<testing::KabschTestSolver>());
                  })
                  .ok());
}

const char* kConfig = R"(
pipeline: { min_inliers: 8, fallback: constant_velocity }
detector: { name: test_gftt, options: { max_corners: 200 } }
stereo_matcher: test_lk_stereo
tracker: test_lk_tracker
outlier_rejectors: []
motion_solvers: [ test_kabsch ]
)";

StatusOr<Pipeline> BuildFromString(const std::string& yaml, const StereoCamera& cam) {
  RegisterTestStages();
  VO_ASSIGN_OR_RETURN(ConfigNode root, ConfigNode::LoadString(yaml, "test.yaml"));
  PipelineBuilder b;
  VO_RETURN_IF_ERROR(b.FromConfig(root));
  b.SetCamera(cam);
  return b.Build();
}

TEST(Registry, UnknownNameListsKnownNames) {
  RegisterTestStages();
  auto d = Registry<Detector>::Create("no_such_detector", ConfigNode());
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kNotFound);
  EXPECT_NE(d.status().message().find("unknown detector 'no_such_detector'"), std::string::npos);
  EXPECT_NE(d.status().message().find("test_gftt"), std::string::npos) << d.status().message();
}

TEST(Registry, DuplicateNameIsRefused) {
  RegisterTestStages();
  EXPECT_FALSE(Registry<MotionSolver>::Register(
                   "test_kabsch", [](const ConfigNode&) -> StatusOr<std::unique_ptr<MotionSolver>> {
                     return std::unique_ptr<MotionSolver>(std::make_unique<testing::KabschTestSolver>());
                   })
                   .ok());
}

TEST(PipelineConfig, UnknownStageNameInConfigNamesKeyAndKnownNames) {
  ShiftedPlane scene;
  auto p = BuildFromString("detector: nope\nstereo_matcher: test_lk_stereo\n", scene.camera);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("test.yaml: detector"), std::string::npos) << p.status().message();
  EXPECT_NE(p.status().message().find("test_gftt"), std::string::npos);
}

TEST(PipelineConfig, UnknownTopLevelKeyIsAnError) {
  ShiftedPlane scene;
  auto p = BuildFromString(std::string(kConfig) + "detectr: test_gftt\n", scene.camera);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("test.yaml: detectr: unknown key"), std::string::npos)
      << p.status().message();
}

TEST(PipelineConfig, StageOptionOutOfRangeNamesFileKeyAndRule) {
  ShiftedPlane scene;
  std::string yaml = kConfig;
  yaml.replace(yaml.find("max_corners: 200"), 16, "max_corners: 2");
  auto p = BuildFromString(yaml, scene.camera);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("test.yaml: detector.options"), std::string::npos)
      << p.status().message();
  EXPECT_NE(p.status().message().find("max_corners = 2. Violated constraint"), std::string::npos)
      << p.status().message();
}

TEST(PipelineConfig, PipelineOptionWrongTypeIsAnError) {
  ShiftedPlane scene;
  std::string yaml = kConfig;
  yaml.replace(yaml.find("min_inliers: 8"), 14, "min_inliers: many");
  auto p = BuildFromString(yaml, scene.camera);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("test.yaml: pipeline.min_inliers: expected an integer"),
            std::string::npos)
      << p.status().message();
}

TEST(PipelineBuilder, RefusesMissingStagesAndBadCamera) {
  PipelineBuilder b;
  ShiftedPlane scene;
  b.SetCamera(scene.camera);
  EXPECT_FALSE(b.Build().ok());
  StereoCamera bad = scene.camera;
  bad.baseline = -1;
  auto p = BuildFromString(kConfig, bad);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("baseline"), std::string::npos);
}

TEST(Pipeline, RecoversTranslationOfAShiftedPlane) {
  ShiftedPlane scene;
  auto p = BuildFromString(kConfig, scene.camera);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  for (int k = 0; k < 6; ++k) {
    auto r = p->Process(scene.Frame(k));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_TRUE(r->success) << r->failure_reason;
    if (k > 0) {
      EXPECT_NEAR(r->T_prev_curr.translation().x(), scene.step_m, 0.02);
      EXPECT_GT(r->num_inliers, 20);
      EXPECT_FALSE(r->stages.empty());
    }
  }
  EXPECT_NEAR(p->T_world_curr().translation().x(), 5 * scene.step_m, 0.05);
}

// MotionResult::inlier_track_ids: one id per final inlier, each the id of a
// current feature that continued a previous one, none twice.
TEST(Pipeline, InlierTrackIdsNameTheFitsFeatures) {
  ShiftedPlane scene;
  auto p = BuildFromString(kConfig, scene.camera);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  for (int k = 0; k < 4; ++k) {
    auto r = p->Process(scene.Frame(k));
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_TRUE(r->success) << r->failure_reason;
    if (k == 0) {
      EXPECT_TRUE(r->inlier_track_ids.empty());
      continue;
    }
    ASSERT_EQ(static_cast<int>(r->inlier_track_ids.size()), r->num_inliers) << "frame " << k;
    std::set<std::int64_t> tracked;
    for (const StereoFeature& f : p->CurrentFeatures()) {
      if (f.left.age > 0) tracked.insert(f.track_id);
    }
    std::set<std::int64_t> seen;
    for (std::int64_t id : r->inlier_track_ids) {
      EXPECT_TRUE(tracked.count(id)) << "frame " << k << ": id " << id << " is no continued track";
      EXPECT_TRUE(seen.insert(id).second) << "frame " << k << ": id " << id << " twice";
    }
  }
}

TEST(Pipeline, SameInputTwiceGivesIdenticalOutput) {
  ShiftedPlane scene;
  std::vector<Eigen::Matrix4d> a, b;
  for (auto* out : {&a, &b}) {
    auto p = BuildFromString(kConfig, scene.camera);
    ASSERT_TRUE(p.ok());
    for (int k = 0; k < 4; ++k) {
      auto r = p->Process(scene.Frame(k));
      ASSERT_TRUE(r.ok());
      out->push_back(r->T_world_curr.matrix());
    }
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(0, std::memcmp(a[i].data(), b[i].data(), sizeof(double) * 16)) << "frame " << i;
  }
}

TEST(Pipeline, BadImageIsAnErrorAndKeepsThePose) {
  ShiftedPlane scene;
  auto p = BuildFromString(kConfig, scene.camera);
  ASSERT_TRUE(p.ok());
  ASSERT_TRUE(p->Process(scene.Frame(0)).ok());
  ASSERT_TRUE(p->Process(scene.Frame(1)).ok());
  const Eigen::Isometry3d before = p->T_world_curr();
  StereoFrame bad = scene.Frame(2);
  bad.right = cv::Mat(10, 10, CV_8UC1, cv::Scalar(0));
  auto r = p->Process(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("frame 2"), std::string::npos) << r.status().message();
  EXPECT_TRUE(p->T_world_curr().isApprox(before));
  StereoFrame color = scene.Frame(2);
  cv::cvtColor(color.left, color.left, cv::COLOR_GRAY2BGR);
  EXPECT_FALSE(p->Process(color).ok());
  auto good = p->Process(scene.Frame(2));
  ASSERT_TRUE(good.ok());
  EXPECT_TRUE(good->success) << good->failure_reason;
}

// Frame k of the scene with both images black.
StereoFrame BlackFrame(const ShiftedPlane& scene, int k) {
  StereoFrame black = scene.Frame(k);
  black.left.setTo(0);
  black.right.setTo(0);
  return black;
}

TEST(Pipeline, BlackFrameIsReportedAndTheRunRecovers) {
  ShiftedPlane scene;
  auto p = BuildFromString(kConfig, scene.camera);
  ASSERT_TRUE(p.ok());
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(p->Process(scene.Frame(k))->success);
  auto r = p->Process(BlackFrame(scene, 3));
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->success);
  EXPECT_FALSE(r->failure_reason.empty());
  EXPECT_EQ(r->fallback, "constant_velocity");
  EXPECT_FALSE(r->covariance_valid);
  // Frame 4 has nothing to track from (frame 3 was black); frame 5 recovers.
  auto r4 = p->Process(scene.Frame(4));
  ASSERT_TRUE(r4.ok());
  auto r5 = p->Process(scene.Frame(5));
  ASSERT_TRUE(r5.ok());
  EXPECT_TRUE(r5->success) << r5->failure_reason;
  EXPECT_NEAR(p->T_world_curr().translation().x(), 5 * scene.step_m, 0.05);
}

// Issue 15: with a full (platform) prior, a failed frame's motion is the
// prior's, with the prior's covariance, although the config says
// constant_velocity; a rotation-only prior (gyro) does not replace it.
TEST(Pipeline, AFailedFrameFallsBackOnThePlatformPrior) {
  for (bool rotation_only : {false, true}) {
    ShiftedPlane scene;
    auto p = BuildFromString(kConfig, scene.camera);
    ASSERT_TRUE(p.ok());
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(p->Process(scene.Frame(k))->success);
    StereoFrame black = BlackFrame(scene, 3);
    black.prior.valid = true;
    black.prior.rotation_only = rotation_only;
    black.prior.T_prev_curr.translation() = Eigen::Vector3d(0.3, 0, 0.1);
    black.prior.covariance = Matrix6d::Identity() * 0.01;
    auto r = p->Process(black);
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r->success);
    if (rotation_only) {
      EXPECT_EQ(r->fallback, "constant_velocity");
    } else {
      EXPECT_EQ(r->fallback, "prior");
      EXPECT_TRUE(r->T_prev_curr.isApprox(black.prior.T_prev_curr));
      EXPECT_TRUE(r->covariance.isApprox(black.prior.covariance));
    }
  }
}

TEST(Pipeline, EffectiveConfigRoundTrips) {
  ShiftedPlane scene;
  auto p = BuildFromString(kConfig, scene.camera);
  ASSERT_TRUE(p.ok());
  const std::string yaml = p->EffectiveConfigYaml();
  EXPECT_NE(yaml.find("max_corners"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("fallback"), std::string::npos) << yaml;
  auto q = BuildFromString(yaml, scene.camera);
  ASSERT_TRUE(q.ok()) << q.status().ToString() << "\n" << yaml;
  EXPECT_EQ(q->EffectiveConfigYaml(), yaml);
}

// add_tracking_covariance: the JPL flow (tracking into the left image) with
// the tracked positions' covariance added to the current points gives a
// larger motion covariance on the same frames, and the same motion to within
// the noise; off, nothing changes (the option only touches Q of this motion).
TEST(Pipeline, AddTrackingCovarianceWidensTheMotionCovariance) {
  ShiftedPlane scene;
  const std::string base = R"(
detector: { name: forstner, options: { max_features: 120 } }
stereo_matcher: { name: pyramid_correlation, options: { levels: [1, 0], min_range: 0.5 } }
tracker: { name: predicted_correlation, options: { refine: none } }
outlier_rejectors: []
motion_solvers: [ { name: ml, options: { residual: "3d" } } ]
)";
  std::vector<double> trace[2];
  std::vector<double> tx[2];
  for (int on = 0; on < 2; ++on) {
    const std::string yaml = std::string("pipeline: { min_inliers: 8, add_tracking_covariance: ") +
                             (on ? "true" : "false") + " }" + base;
    auto p = BuildFromString(yaml, scene.camera);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    for (int k = 0; k < 4; ++k) {
      // Pixel noise (3 DN, seeded) so that the tracker's covariance is not
      // just its floor.
      StereoFrame f = scene.Frame(k);
      for (cv::Mat* img : {&f.left, &f.right}) {
        cv::Mat n(img->size(), CV_16SC1);
        cv::RNG rng(static_cast<std::uint64_t>(100 + k + (img == &f.right ? 50 : 0)));
        rng.fill(n, cv::RNG::NORMAL, 0, 3);
        cv::Mat s16;
        img->convertTo(s16, CV_16SC1);
        s16 += n;
        s16.convertTo(*img, CV_8UC1);
      }
      auto r = p->Process(f);
      ASSERT_TRUE(r.ok()) << r.status().ToString();
      ASSERT_TRUE(r->success) << r->failure_reason;
      if (k == 0) continue;
      ASSERT_TRUE(r->covariance_valid);
      trace[on].push_back(r->covariance.trace());
      tx[on].push_back(r->T_prev_curr.translation().x());
    }
  }
  for (std::size_t i = 0; i < trace[0].size(); ++i) {
    EXPECT_GT(trace[1][i], 1.05 * trace[0][i]) << "frame " << i + 1;
    EXPECT_NEAR(tx[0][i], scene.step_m, 0.01);
    EXPECT_NEAR(tx[1][i], scene.step_m, 0.01);
  }
}

}  // namespace
}  // namespace vo
