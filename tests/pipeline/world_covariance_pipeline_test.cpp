// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// MotionResult::world_covariance (issue 16): the pipeline composes every
// frame's motion covariance along the chain with the configured common scale
// error, exactly as vo/geometry/world_covariance.h does; a bad
// world_scale_sigma is refused with the option's name.
#include <gtest/gtest.h>

#include "vo/geometry/world_covariance.h"
#include "vo/pipeline.h"
#include "vo/sim/world.h"
#include "support/presets.h"

namespace vo {
namespace {

StatusOr<Pipeline> Build(const std::string& pipeline_yaml, const StereoCamera& camera) {
  const std::string yaml =
      pipeline_yaml +
      "detector: { name: fast_grid, options: { descriptor: brief } }\n"
      "stereo_matcher: brief_stereo\n"
      "tracker: brief_temporal\n"
      "outlier_rejectors: [ ransac_f, rigidity ]\n"
      "motion_solvers: [ schonemann, { name: ml, options: { residual: reprojection } } ]\n";
  VO_ASSIGN_OR_RETURN(ConfigNode root, ConfigNode::LoadString(yaml, "world.yaml"));
  return testing::BuildFromConfig(root, camera);
}

TEST(WorldCovariancePipeline, IsTheChainOfTheMotionCovariancesWithTheScaleTerm) {
  const int n = 8;
  auto sc = sim::MakeScenario("forward", n, 3);
  ASSERT_TRUE(sc.ok());
  auto p = Build("pipeline: { world_scale_sigma: 0.002, world_rotation_sigma: 0.0001 }\n",
                 sc->camera);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  WorldCovarianceChain chain(0.002, 0.0001);
  sim::RenderOptions ro;
  ro.noise_sigma = 2.0;
  for (int i = 0; i < n; ++i) {
    StereoFrame f;
    ASSERT_TRUE(sim::RenderStereo(*sc->world, sc->camera,
                                  sc->T_world_cam[static_cast<std::size_t>(i)], ro,
                                  static_cast<std::uint64_t>(i + 1), &f)
                    .ok());
    f.index = i;
    auto r = p->Process(f);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_TRUE(r->success) << r->failure_reason;
    if (i > 0) chain.Append(r->T_prev_curr, r->covariance);
    EXPECT_EQ(r->world_covariance, chain.covariance()) << "frame " << i;
  }
  // The scale term is there: larger than the independent chain along the
  // direction of travel (forward: the camera's z).
  EXPECT_GT(chain.covariance()(5, 5), chain.independent()(5, 5) * 1.05);
  // And the rotation-rate term: the world rotation's variance grows by at
  // least (distance x sigma)^2 on each axis.
  const double d = p->T_world_curr().translation().norm();
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(chain.covariance()(k, k) - chain.independent()(k, k), 0.9 * d * d * 1e-8) << k;
  }
}

TEST(WorldCovariancePipeline, ABadScaleSigmaIsRefusedByName) {
  auto sc = sim::MakeScenario("forward", 2, 3);
  ASSERT_TRUE(sc.ok());
  for (const char* v : {"-0.1", "0.5", ".nan"}) {
    auto p = Build(std::string("pipeline: { world_scale_sigma: ") + v + " }\n", sc->camera);
    ASSERT_FALSE(p.ok()) << v;
    EXPECT_NE(p.status().message().find("world_scale_sigma"), std::string::npos)
        << p.status().message();
  }
  for (const char* v : {"-1e-5", "0.01", ".nan"}) {
    auto p = Build(std::string("pipeline: { world_rotation_sigma: ") + v + " }\n", sc->camera);
    ASSERT_FALSE(p.ok()) << v;
    EXPECT_NE(p.status().message().find("world_rotation_sigma"), std::string::npos)
        << p.status().message();
  }
}

}  // namespace
}  // namespace vo
