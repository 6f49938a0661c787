// vo-test-libs: vo_core vo_sim vo_io vo_camera vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/sim/trajectories.h"

#include <cmath>

#include <gtest/gtest.h>

#include "vo/geometry/so3.h"
#include "vo/sim/cube.h"
#include "vo/sim/world.h"

namespace vo {
namespace sim {
namespace {
constexpr double kDeg = M_PI / 180.0;

TEST(Trajectories, JohanssonExperiments) {
  const Poses still = StillTrajectory();
  ASSERT_EQ(still.size(), 59u);
  EXPECT_TRUE(still[0].isApprox(Eigen::Isometry3d::Identity()));
  double max_t = 0, max_r = 0;
  for (const auto& T : still) {
    max_t = std::max(max_t, T.translation().norm());
    max_r = std::max(max_r, RotationAngle(T.linear()));
  }
  EXPECT_GT(max_t, 1e-5);
  EXPECT_LT(max_t, 2e-3);
  EXPECT_LT(max_r, 0.1 * kDeg);

  const Poses rot = Rotate90Trajectory();
  EXPECT_NEAR(RotationAngle(rot.back().linear()), 90 * kDeg, 1e-9);
  // About the vertical axis: camera y (down).
  EXPECT_NEAR(std::abs(LogSO3(rot.back().linear()).normalized().y()), 1.0, 1e-9);
  EXPECT_LT(rot.back().translation().norm(), 1e-12);

  EXPECT_NEAR(ForwardTrajectory().back().translation().z(), 0.9, 1e-12);
  EXPECT_NEAR(SidewaysTrajectory().back().translation().x(), 0.9, 1e-12);
  EXPECT_NEAR(PathLength(ForwardTrajectory()), 0.9, 1e-12);

  const Poses free = FreeTrajectory();
  EXPECT_TRUE(free[0].isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_GT(PathLength(free), 0.9);
}

TEST(Trajectories, Johansson6ReproducesHisGroundTruth) {
  const Poses p = Johansson6Trajectory();
  ASSERT_EQ(p.size(), 151u);
  // Johansson Table 4.7: x = -0.1421, y = 0, z = -0.5414 in his frame (z
  // backwards) → z = +0.5414 in ours. (His x = -0.1421 vs the exact -0.1414.)
  EXPECT_NEAR(p.back().translation().x(), -0.2 * std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(p.back().translation().x(), -0.1421, 0.001);
  EXPECT_NEAR(p.back().translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(p.back().translation().z(), 0.5414, 1e-4);
  EXPECT_NEAR(RotationAngle(p.back().linear()), 90 * kDeg, 1e-9);
  EXPECT_NEAR(PathLength(p), 0.6, 1e-9);
}

TEST(Trajectories, DriveIsCarLike) {
  const Poses d = DriveTrajectory();
  EXPECT_GE(PathLength(d), 500.0);
  double max_step = 0, min_step = 1e9, max_pitch_roll = 0, max_turn = 0;
  for (std::size_t i = 1; i < d.size(); ++i) {
    const Eigen::Isometry3d rel = d[i - 1].inverse() * d[i];
    const double step = rel.translation().norm();
    max_step = std::max(max_step, step);
    min_step = std::min(min_step, step);
    max_turn = std::max(max_turn, RotationAngle(rel.linear()));
    // Camera y axis stays close to the world vertical.
    max_pitch_roll = std::max(max_pitch_roll, std::acos(d[i].linear().col(1).y()));
    // Forward motion along the camera's own z.
    EXPECT_GT(rel.translation().z(), 0.8 * step);
  }
  EXPECT_LT(max_step, 1.25);
  EXPECT_GT(min_step, 0.75);
  EXPECT_LT(max_pitch_roll, 1.0 * kDeg);
  EXPECT_LT(max_turn, 2.0 * kDeg);
  EXPECT_GT(max_turn, 0.2 * kDeg);  // it does curve
  EXPECT_TRUE(MakeTrajectory("drive", 30).ok());
  EXPECT_FALSE(MakeTrajectory("drive", 1).ok());
  EXPECT_FALSE(MakeTrajectory("fly").ok());
}

TEST(Cube, NoiseFreeObservationsAreExact) {
  const StereoCamera cam = DefaultTestCamera();
  auto ex = MakeCubeExperiment(cam);
  ASSERT_TRUE(ex.ok()) << ex.status().ToString();
  ASSERT_EQ(ex->T_world_cam.size(), 151u);
  ASSERT_EQ(ex->pairs.size(), 150u);
  ASSERT_EQ(ex->frames.size(), 151u);
  EXPECT_EQ(ex->frames[0].size(), 27u);
  for (const auto& pair : ex->pairs) {
    ASSERT_EQ(pair.prev.size(), 27u);
    ASSERT_EQ(pair.curr.size(), 27u);
    for (std::size_t k = 0; k < 27; ++k) {
      EXPECT_EQ(pair.prev[k].track_id, pair.curr[k].track_id);
      const Eigen::Vector3d back = pair.T_prev_curr * pair.curr[k].p_cam;
      EXPECT_LT((back - pair.prev[k].p_cam).norm(), 1e-9);
      EXPECT_NEAR(pair.prev[k].left.uv.x() - pair.prev[k].right.uv.x(),
                  cam.fx * cam.baseline / pair.prev[k].p_cam.z(), 1e-9);
    }
  }
  // Centre point of the cube in frame 0 at (0, 0, 2).
  EXPECT_LT((ex->pairs[0].prev[13].p_cam - Eigen::Vector3d(0, 0, 2)).norm(), 1e-12);
  // The world-fixed cube leaves the view during the 90 deg turn.
  EXPECT_LT(ex->frames.back().size(), 27u);
}

TEST(Cube, UniformNoiseAndPropagatedCovariance) {
  const StereoCamera cam = DefaultTestCamera();
  CubeOptions o;
  o.noise_px = 0.5;
  o.seed = 3;
  auto ex = MakeCubeExperiment(cam, o);
  ASSERT_TRUE(ex.ok());
  auto clean = MakeCubeExperiment(cam);
  double max_dev = 0, mean_z_err2 = 0, mean_z_var = 0;
  int n = 0;
  for (std::size_t f = 0; f < ex->pairs.size(); ++f) {
    for (std::size_t k = 0; k < 27; ++k) {
      const StereoFeature& a = ex->pairs[f].prev[k];
      const StereoFeature& b = clean->pairs[f].prev[k];
      max_dev = std::max({max_dev, (a.left.uv - b.left.uv).cwiseAbs().maxCoeff(),
                          (a.right.uv - b.right.uv).cwiseAbs().maxCoeff()});
      EXPECT_GT(a.covariance.determinant(), 0.0);
      EXPECT_NEAR(a.left.covariance(0, 0), 0.25 / 3, 1e-12);
      mean_z_err2 += std::pow(a.p_cam.z() - b.p_cam.z(), 2);
      mean_z_var += a.covariance(2, 2);
      ++n;
    }
  }
  EXPECT_LE(max_dev, 0.5);
  EXPECT_GT(max_dev, 0.45);
  // The propagated depth variance predicts the actual scatter (within 20 %).
  EXPECT_NEAR(mean_z_err2 / n, mean_z_var / n, 0.2 * mean_z_var / n);
  // Same seed → same data.
  auto again = MakeCubeExperiment(cam, o);
  EXPECT_EQ(again->pairs[77].curr[5].left.uv, ex->pairs[77].curr[5].left.uv);
  o.noise_px = -1;
  EXPECT_FALSE(MakeCubeExperiment(cam, o).ok());
}

}  // namespace
}  // namespace sim
}  // namespace vo
