// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/plugin.h"

#include <gtest/gtest.h>

#include "support/shifted_plane.h"
#include "support/test_stages.h"
#include "vo/pipeline.h"
#include "vo/registry.h"

namespace vo {
namespace {

TEST(Plugin, WrongApiVersionIsRefusedNamingBothVersions) {
  Status s = LoadPlugin(VO_WRONG_VERSION_PLUGIN);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("stage API version " + std::to_string(VO_STAGE_API_VERSION + 1)),
            std::string::npos)
      << s.message();
  EXPECT_NE(s.message().find("provides version " + std::to_string(VO_STAGE_API_VERSION)),
            std::string::npos);
}

TEST(Plugin, PluginOfThePreviousApiIsRefusedAsOlder) {
  // Version 7 plugins predate MotionEstimate::covariance_calibration (docs/plugins.md
  // history).
  Status s = LoadPlugin(VO_OLD_VERSION_PLUGIN);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("built for stage API version " +
                             std::to_string(VO_STAGE_API_VERSION - 1)),
            std::string::npos)
      << s.message();
  EXPECT_NE(s.message().find("it is older"), std::string::npos) << s.message();
  EXPECT_EQ(VO_STAGE_API_VERSION, 9);
}

TEST(Plugin, MissingFileAndNonPluginAreRefused) {
  Status missing = LoadPlugin("/nonexistent/libplugin.so");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("does not exist"), std::string::npos);
  Status not_plugin = LoadPlugin(VO_NOT_A_PLUGIN);
  ASSERT_FALSE(not_plugin.ok());
  EXPECT_NE(not_plugin.message().find("vo_plugin_info"), std::string::npos) << not_plugin.message();
  Status text = LoadPlugin(VO_SOURCE_DIR "/LICENSE");
  ASSERT_FALSE(text.ok());
  EXPECT_NE(text.message().find("not a loadable shared library"), std::string::npos);
}

TEST(Plugin, ExamplePluginAddsADetectorThatRunsInAPipeline) {
#ifndef VO_GFTT_PLUGIN
  GTEST_SKIP() << "needs the example plugin (configure with VO_BUILD_EXAMPLES=ON)";
#else
  ASSERT_FALSE(Registry<Detector>::Has("gftt"));
  const std::string yaml = std::string("plugins: [ \"") + VO_GFTT_PLUGIN + "\" ]\n" +
                           "detector: { name: gftt, options: { max_features: 250 } }\n";
  auto root = ConfigNode::LoadString(yaml, "plugin.yaml");
  ASSERT_TRUE(root.ok());
  PipelineBuilder b;
  ASSERT_TRUE(b.FromConfig(*root).ok());
  EXPECT_TRUE(Registry<Detector>::Has("gftt"));
  testing::ShiftedPlane scene;
  b.SetCamera(scene.camera)
      .SetStereoMatcher(std::make_unique<testing::LkTestStereoMatcher>())
      .SetTracker(std::make_unique<testing::LkTestTracker>())
      .AddMotionSolver(std::make_unique<testing::KabschTestSolver>());
  auto p = b.Build();
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  for (int k = 0; k < 3; ++k) {
    auto r = p->Process(scene.Frame(k));
    ASSERT_TRUE(r.ok());
    ASSERT_TRUE(r->success) << r->failure_reason;
    bool ran = false;
    for (const StageSummary& st : r->stages) ran = ran || (st.stage == "detector" && st.name == "gftt");
    EXPECT_TRUE(ran) << "the plugin detector did not run";
  }
  EXPECT_NEAR(p->T_world_curr().translation().x(), 2 * scene.step_m, 0.02);
  // Loading the same plugin again is a no-op.
  EXPECT_TRUE(LoadPlugin(VO_GFTT_PLUGIN).ok());
#endif
}

}  // namespace
}  // namespace vo
