// vo-test-libs: vo_core vo_sim vo_io vo_camera vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/sim/simulate.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "vo/io/kitti.h"

namespace vo {
namespace sim {
namespace {
namespace fs = std::filesystem;

TEST(Simulate, WritesKittiLayoutReadableByKittiSequence) {
  auto sc = MakeScenario("forward", 6, 3);
  ASSERT_TRUE(sc.ok());
  const fs::path dir = fs::temp_directory_path() / "vo_simulate_test";
  fs::remove_all(dir);
  SimulateOptions o;
  o.render.noise_sigma = 1.0;
  auto n = WriteKittiScenario(*sc, dir.string(), o);
  ASSERT_TRUE(n.ok()) << n.status().ToString();
  EXPECT_EQ(*n, 6);
  auto seq = KittiSequence::Open(dir.string());
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_EQ(seq->size(), 6);
  EXPECT_NEAR(seq->camera().fx, sc->camera.fx, 1e-9);
  EXPECT_NEAR(seq->camera().baseline, sc->camera.baseline, 1e-12);
  EXPECT_EQ(seq->camera().width, sc->camera.width);
  ASSERT_TRUE(seq->has_ground_truth());
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT((seq->ground_truth()[i].matrix() - sc->T_world_cam[i].matrix()).norm(), 1e-9);
  }
  // The PNGs hold exactly what the renderer produces.
  StereoFrame f;
  ASSERT_TRUE(RenderStereo(*sc->world, sc->camera, sc->T_world_cam[4], o.render,
                           o.seed * 1000003ULL + 4, &f)
                  .ok());
  auto r = seq->Read(4);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(cv::norm(r->left, f.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(r->right, f.right, cv::NORM_INF), 0.0);
  EXPECT_NEAR(r->timestamp, 0.4, 1e-9);
  fs::remove_all(dir);
}

TEST(Simulate, FrameDropsLeaveGapsInTimes) {
  auto sc = MakeScenario("sideways", 30, 1);
  ASSERT_TRUE(sc.ok());
  const fs::path dir = fs::temp_directory_path() / "vo_simulate_drop_test";
  fs::remove_all(dir);
  SimulateOptions o;
  o.drop_probability = 0.3;
  o.render.supersample = 1;
  auto n = WriteKittiScenario(*sc, dir.string(), o);
  ASSERT_TRUE(n.ok());
  const auto kept = KeptFrames(30, 0.3, 1);
  EXPECT_EQ(*n, static_cast<int>(kept.size()));
  EXPECT_LT(*n, 30);
  auto seq = KittiSequence::Open(dir.string());
  ASSERT_TRUE(seq.ok());
  for (int i = 0; i < seq->size(); ++i) {
    EXPECT_NEAR(seq->timestamps()[i], 0.1 * kept[i], 1e-6);
    EXPECT_NEAR(seq->ground_truth()[i].translation().x(), sc->T_world_cam[kept[i]].translation().x(), 1e-9);
  }
  o.drop_probability = 1.0;
  EXPECT_FALSE(WriteKittiScenario(*sc, dir.string(), o).ok());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sim
}  // namespace vo
