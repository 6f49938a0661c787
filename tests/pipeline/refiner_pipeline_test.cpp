// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The back end in the pipeline (issue 13): window_ba from a config refines
// the window and reports it; "none" changes nothing; a refiner registered by
// name (as a plugin registers one) runs from the config; the effective config
// names the refiner.
#include <gtest/gtest.h>

#include "vo/pipeline.h"
#include "vo/refiner.h"
#include "vo/registry.h"
#include "vo/sim/world.h"

namespace vo {
namespace {

std::vector<StereoFrame> Frames(int n) {
  std::vector<StereoFrame> frames;
  auto sc = sim::MakeScenario("forward", n, 3);
  EXPECT_TRUE(sc.ok());
  sim::RenderOptions ro;
  ro.noise_sigma = 2.0;
  for (int i = 0; i < n; ++i) {
    StereoFrame f;
    EXPECT_TRUE(sim::RenderStereo(*sc->world, sc->camera, sc->T_world_cam[static_cast<std::size_t>(i)],
                                  ro, static_cast<std::uint64_t>(i + 1), &f)
                    .ok());
    f.index = i;
    frames.push_back(std::move(f));
  }
  return frames;
}

StatusOr<Pipeline> Build(const std::string& refiner_yaml) {
  const std::string yaml =
      "detector: { name: fast_grid, options: { descriptor: brief } }\n"
      "stereo_matcher: brief_stereo\n"
      "tracker: brief_temporal\n"
      "outlier_rejectors: [ ransac_f, rigidity ]\n"
      "motion_solvers: [ schonemann, { name: ml, options: { residual: reprojection } } ]\n" +
      refiner_yaml;
  VO_ASSIGN_OR_RETURN(ConfigNode root, ConfigNode::LoadString(yaml, "refiner.yaml"));
  PipelineBuilder b;
  VO_RETURN_IF_ERROR(b.FromConfig(root));
  auto sc = sim::MakeScenario("forward", 2, 3);
  VO_RETURN_IF_ERROR(sc.status());
  b.SetCamera(sc->camera);
  return b.Build();
}

TEST(RefinerPipeline, WindowBaRefinesTheWindowAndContinuesFromTheRefinedPose) {
  auto p = Build("refiner: { name: window_ba, options: { window_frames: 4, min_landmarks: 10 } }\n");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_NE(p->EffectiveConfigYaml().find("window_ba"), std::string::npos);
  int refined_frames = 0;
  for (const StereoFrame& f : Frames(8)) {
    auto r = p->Process(f);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    if (r->refined.empty()) continue;
    ++refined_frames;
    EXPECT_LE(r->refined.size(), 3u) << "the oldest of 4 frames is the gauge";
    EXPECT_EQ(r->refined.back().frame_index, r->frame_index);
    EXPECT_TRUE(r->refined.back().T_world_cam.matrix() == r->T_world_curr.matrix());
    EXPECT_TRUE(r->T_world_curr.matrix() == p->T_world_curr().matrix());
    EXPECT_TRUE(r->refined_covariance_valid);
    bool has_stage = false;
    for (const StageSummary& s : r->stages) has_stage = has_stage || s.stage == "refiner";
    EXPECT_TRUE(has_stage);
  }
  EXPECT_GE(refined_frames, 6);
}

TEST(RefinerPipeline, NoneIsTheDefaultAndIsNeverCalled) {
  auto a = Build("");
  auto b = Build("refiner: none\n");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->EffectiveConfigYaml().find("refiner"), std::string::npos);
  for (const StereoFrame& f : Frames(4)) {
    auto ra = a->Process(f);
    auto rb = b->Process(f);
    ASSERT_TRUE(ra.ok() && rb.ok());
    EXPECT_TRUE(ra->refined.empty());
    EXPECT_TRUE(ra->T_world_curr.matrix() == rb->T_world_curr.matrix());
    for (const StageSummary& s : ra->stages) EXPECT_NE(s.stage, "refiner");
  }
}

// A third-party back end: holds every pose but moves the newest by 1 mm in x.
class NudgeRefiner final : public Refiner {
 public:
  std::string name() const override { return "test_nudge"; }
  int window_frames() const override { return 3; }

 private:
  Status DoRefine(const RefinerInput& input, RefinerOutput* out) override {
    (void)input;
    out->T_world_cam.back().translation().x() += 1e-3;
    out->refined = true;
    return OkStatus();
  }
};

TEST(RefinerPipeline, ARefinerRegisteredByNameRunsFromTheConfig) {
  ASSERT_TRUE(Registry<Refiner>::Register("test_nudge", [](const ConfigNode&) {
                return StatusOr<std::unique_ptr<Refiner>>(std::make_unique<NudgeRefiner>());
              }).ok());
  auto p = Build("refiner: test_nudge\n");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  auto q = Build("");
  ASSERT_TRUE(q.ok());
  double dx = 0.0;
  for (const StereoFrame& f : Frames(4)) {
    auto r = p->Process(f);
    auto s = q->Process(f);
    ASSERT_TRUE(r.ok() && s.ok());
    dx = r->T_world_curr.translation().x() - s->T_world_curr.translation().x();
  }
  EXPECT_NEAR(dx, 3e-3, 1e-3) << "three nudged frames";
  auto bad = Build("refiner: { name: window_ba, options: { window_frames: 1 } }\n");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("window_frames"), std::string::npos);
}

}  // namespace
}  // namespace vo
