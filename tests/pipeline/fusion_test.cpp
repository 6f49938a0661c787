// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Front + rear stereo heads (MotionEstimationFusion, Doc 6.5 p.29): one fit
// over both heads' points. On the synthetic street the rear rig must reduce the
// rotation error of the frame-to-frame motion.
#include <cmath>

#include <gtest/gtest.h>

#include "vo/eval/metrics.h"
#include "vo/geometry/so3.h"
#include "vo/pipeline.h"
#include "vo/sim/world.h"

namespace vo {
namespace {

const char* kConfig = R"(
pipeline: { min_inliers: 8, fallback: constant_velocity }
detector: { name: fast_grid, options: { descriptor: brief, target_per_cell: 12 } }
stereo_matcher: brief_stereo
tracker: brief_temporal
outlier_rejectors: [ ransac_f, rigidity ]
motion_solvers: [ schonemann, { name: ml, options: { residual: "3d" } } ]
)";

struct RunStats {
  double rot_rmse_deg = 0;
  double trans_rmse_m = 0;
  int failed = 0;
  long rear_features = 0;
};

RunStats RunDrive(bool with_rear, int frames) {
  RunStats out;
  // Start 30 m into the street so the rear rig sees facades, not the void
  // behind the start of the generated world.
  const int skip = 30;
  auto sc = sim::MakeScenario("drive", frames + skip, 3);
  EXPECT_TRUE(sc.ok()) << sc.status().ToString();
  if (!sc.ok()) return out;
  // Rear rig: 2 m behind the front rig, looking backwards (yaw 180 deg).
  Eigen::Isometry3d T_front_rear = Eigen::Isometry3d::Identity();
  T_front_rear.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T_front_rear.translation() = Eigen::Vector3d(0, 0, -2.0);
  auto root = ConfigNode::LoadString(kConfig, "fusion.yaml");
  EXPECT_TRUE(root.ok());
  PipelineBuilder b;
  EXPECT_TRUE(b.FromConfig(*root).ok());
  b.SetCamera(sc->camera);
  if (with_rear) b.AddHead(sc->camera, T_front_rear);
  auto p = b.Build();
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  if (!p.ok()) return out;
  sim::RenderOptions ro;
  ro.noise_sigma = 2.0;
  double sr = 0, st = 0;
  int n = 0;
  for (int i = skip; i < frames + skip; ++i) {
    const Eigen::Isometry3d& T_world_front = sc->T_world_cam[static_cast<std::size_t>(i)];
    std::vector<StereoFrame> pair(with_rear ? 2 : 1);
    EXPECT_TRUE(sim::RenderStereo(*sc->world, sc->camera, T_world_front, ro, 10 + i, &pair[0]).ok());
    if (with_rear) {
      EXPECT_TRUE(sim::RenderStereo(*sc->world, sc->camera, T_world_front * T_front_rear, ro,
                                    5000 + i, &pair[1]).ok());
    }
    for (StereoFrame& f : pair) f.index = i;
    auto r = p->ProcessHeads(pair);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    if (!r.ok()) return out;
    if (i == skip) continue;
    if (with_rear) {
      int rear = 0;
      for (const StageSummary& st : r->stages) {
        if (st.stage == "stereo_matcher[1]") rear += st.output_count;
      }
      out.rear_features += rear;
    }
    if (!r->success) ++out.failed;
    const Eigen::Isometry3d T_true =
        sc->T_world_cam[static_cast<std::size_t>(i - 1)].inverse() * T_world_front;
    const Vector6d e = RightPerturbationError(r->T_prev_curr, T_true);
    sr += e.head<3>().squaredNorm();
    st += e.tail<3>().squaredNorm();
    ++n;
  }
  out.rot_rmse_deg = std::sqrt(sr / n) * 180.0 / M_PI;
  out.trans_rmse_m = std::sqrt(st / n);
  return out;
}

TEST(Fusion, RearHeadReducesTheRotationError) {
  const int frames = 40;
  RunStats front = RunDrive(false, frames);
  RunStats both = RunDrive(true, frames);
  std::cout << "front only: rotation RMSE " << front.rot_rmse_deg << " deg, translation RMSE "
            << front.trans_rmse_m << " m, failed " << front.failed << "\n"
            << "front+rear: rotation RMSE " << both.rot_rmse_deg << " deg, translation RMSE "
            << both.trans_rmse_m << " m, failed " << both.failed << ", rear stereo features/frame "
            << both.rear_features / (frames - 1) << "\n";
  EXPECT_EQ(front.failed, 0);
  EXPECT_EQ(both.failed, 0);
  EXPECT_LT(both.rot_rmse_deg, front.rot_rmse_deg);
}

TEST(Fusion, RefusesWrongFrameCountAndReprojectionSolvers) {
  StereoCamera cam = sim::DefaultTestCamera();
  auto root = ConfigNode::LoadString(kConfig, "fusion.yaml");
  ASSERT_TRUE(root.ok());
  PipelineBuilder b;
  ASSERT_TRUE(b.FromConfig(*root).ok());
  b.SetCamera(cam).AddHead(cam, Eigen::Isometry3d::Identity());
  auto p = b.Build();
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->num_heads(), 2);
  StereoFrame f;
  f.left = cv::Mat(cam.height, cam.width, CV_8UC1, cv::Scalar(0));
  f.right = f.left.clone();
  EXPECT_FALSE(p->Process(f).ok());
  EXPECT_FALSE(p->ProcessHeads({f}).ok());
  EXPECT_TRUE(p->ProcessHeads({f, f}).ok());

  std::string yaml = kConfig;
  yaml.replace(yaml.find("residual: \"3d\""), 14, "residual: reprojection");
  auto root2 = ConfigNode::LoadString(yaml, "fusion.yaml");
  ASSERT_TRUE(root2.ok());
  PipelineBuilder b2;
  ASSERT_TRUE(b2.FromConfig(*root2).ok());
  b2.SetCamera(cam).AddHead(cam, Eigen::Isometry3d::Identity());
  auto p2 = b2.Build();
  ASSERT_FALSE(p2.ok());
  EXPECT_NE(p2.status().message().find("reprojection"), std::string::npos);
}

}  // namespace
}  // namespace vo
