// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The renderer's CAHVOR camera (issue 15): raw images through a distorted
// CAHVOR pair, rectified by CahvStereoRectifier, give the pipeline a
// trajectory whose t_err is within 10 % of (not more than 1.1 x) that of the
// same scene rendered through the scenario's pinhole pair.
// vo-test-cost: 1000
#include "vo/sim/cahv_render.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "vo/camera/cahv_rectifier.h"
#include "vo/eval/metrics.h"
#include "vo/pipeline.h"

namespace vo {
namespace {

// The scenario's rectified camera as a CAHV(OR) pair with radial distortion R.
CahvorModel AsCahvor(const StereoCamera& c, bool right, const Eigen::Vector3d& R) {
  CahvorModel m;
  m.cahv.C = Eigen::Vector3d(right ? c.baseline : 0.0, 0, 0);
  m.cahv.A = Eigen::Vector3d::UnitZ();
  m.cahv.H = Eigen::Vector3d(c.fx, 0, c.cx);
  m.cahv.V = Eigen::Vector3d(0, c.fy, c.cy);
  m.cahv.width = c.width;
  m.cahv.height = c.height;
  m.O = Eigen::Vector3d::UnitZ();
  m.R = R;
  return m;
}

TEST(RenderCahvView, UndistortedModelMatchesThePinholeRender) {
  auto sc = sim::MakeScenario("drive", 2, 1);
  ASSERT_TRUE(sc.ok());
  const StereoCamera& cam = sc->camera;
  cv::Mat direct, through;
  ASSERT_TRUE(sim::RenderView(*sc->world, cam, sc->T_world_cam[0], {}, 7, &direct).ok());
  ASSERT_TRUE(sim::RenderCahvView(*sc->world, CahvFamilyModel{AsCahvor(cam, false, {0, 0, 0})},
                                  sc->T_world_cam[0], {}, 7, &through)
                  .ok());
  ASSERT_EQ(through.size(), direct.size());
  cv::Mat diff;
  cv::absdiff(direct, through, diff);
  const double mean = cv::mean(diff)[0];
  std::printf("CAHV render vs pinhole render: mean |difference| %.2f grey levels\n", mean);
  EXPECT_LT(mean, 4.0);
}

// One prepared renderer, reused over frames and noise seeds, gives the bytes of
// a fresh RenderCahvView each time (the rays are the model's alone).
TEST(CahvViewRenderer, ReusedRendererGivesTheBytesOfRenderCahvView) {
  auto sc = sim::MakeScenario("drive", 3, 1);
  ASSERT_TRUE(sc.ok());
  const CahvFamilyModel model{AsCahvor(sc->camera, false, Eigen::Vector3d(0.0, -0.08, 0.01))};
  auto view = sim::CahvViewRenderer::Create(model);
  ASSERT_TRUE(view.ok()) << view.status().ToString();
  sim::RenderOptions ro;
  ro.noise_sigma = 2.0;
  for (int i = 0; i < 3; ++i) {
    cv::Mat reused, fresh;
    ASSERT_TRUE(view->Render(*sc->world, sc->T_world_cam[i], ro, 10 + i, &reused).ok());
    ASSERT_TRUE(
        sim::RenderCahvView(*sc->world, model, sc->T_world_cam[i], ro, 10 + i, &fresh).ok());
    ASSERT_EQ(reused.size(), fresh.size());
    EXPECT_EQ(cv::countNonZero(reused != fresh), 0) << "frame " << i;
  }
  // Errors are those of the model: no Dimensions.
  CahvorModel bad = AsCahvor(sc->camera, false, Eigen::Vector3d::Zero());
  bad.cahv.width = 0;
  EXPECT_FALSE(sim::CahvViewRenderer::Create(CahvFamilyModel{bad}).ok());
}

struct DriveRun {
  double t_err_pct = 0.0;
  int failed = 0;
};

template <class Render>
DriveRun RunDrive(const sim::Scenario& sc, const StereoCamera& camera, Render render) {
  auto root = ConfigNode::LoadFile(std::string(VO_SOURCE_DIR) + "/configs/best.yaml");
  EXPECT_TRUE(root.ok());
  PipelineBuilder b;
  EXPECT_TRUE(b.FromConfig(*root).ok());
  b.SetCamera(camera);
  auto p = b.Build();
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  DriveRun out;
  std::vector<Eigen::Isometry3d> est, gt;
  for (std::size_t i = 0; i < sc.T_world_cam.size(); ++i) {
    StereoFrame f;
    EXPECT_TRUE(render(i, &f).ok());
    f.index = static_cast<int>(i);
    f.timestamp = sc.frame_interval_s * i;
    auto r = p->Process(f);
    EXPECT_TRUE(r.ok());
    if (!r.ok()) return out;
    out.failed += !r->success;
    est.push_back(r->T_world_curr);
    gt.push_back(sc.T_world_cam.front().inverse() * sc.T_world_cam[i]);
  }
  eval::EvalOptions eo;
  eo.segment_lengths_m = {5, 10, 20};
  auto e = eval::Evaluate(gt, est, eo);
  EXPECT_TRUE(e.ok()) << e.status().ToString();
  if (e.ok()) out.t_err_pct = e->t_err_pct;
  return out;
}

// t_err of one 40-frame run moves by +-30 % with the pixel noise draw alone
// (measured), so both cameras are compared on the mean over eight noise
// seeds of the same scene. Three were too few: with fast_grid's
// settle_first_frame (session 15) the pinhole mean of seeds 1000-3000 went
// 0.128 -> 0.082 % and CAHVOR 0.090 -> 0.092 %, +12 % by chance; over the
// eight seeds pinhole 0.097 %, CAHVOR 0.087 % (-9.5 %).
TEST(RenderCahvStereo, RectifiedCahvorRunIsWithinTenPercentOfThePinholeRun) {
  constexpr int kFrames = 40;
  auto sc = sim::MakeScenario("drive", kFrames, 1);
  ASSERT_TRUE(sc.ok());
  sim::RenderOptions ro;
  ro.noise_sigma = 1.0;
  // Barrel distortion: ~14 px at the KITTI-like image's corners.
  const Eigen::Vector3d R(0.0, -0.08, 0.01);
  const CahvFamilyModel left{AsCahvor(sc->camera, false, R)};
  const CahvFamilyModel right{AsCahvor(sc->camera, true, R)};
  auto rect = CahvStereoRectifier::Create(left, right);
  ASSERT_TRUE(rect.ok()) << rect.status().message();
  auto left_view = sim::CahvViewRenderer::Create(left);
  auto right_view = sim::CahvViewRenderer::Create(right);
  ASSERT_TRUE(left_view.ok() && right_view.ok());
  double pinhole = 0.0, cahvor = 0.0;
  const std::vector<std::uint64_t> seeds = {1000u, 2000u, 3000u, 4000u, 5000u, 6000u, 7000u, 8000u};
  for (std::uint64_t seed : seeds) {
    const DriveRun p = RunDrive(*sc, sc->camera, [&](std::size_t i, StereoFrame* f) {
      return sim::RenderStereo(*sc->world, sc->camera, sc->T_world_cam[i], ro, seed + i, f);
    });
    const DriveRun c = RunDrive(*sc, rect->camera(), [&](std::size_t i, StereoFrame* f) {
      StereoFrame raw;
      VO_RETURN_IF_ERROR(
          sim::RenderCahvStereo(*sc->world, *left_view, *right_view, sc->T_world_cam[i], ro,
                                seed + i, &raw));
      return rect->Rectify(raw.left, raw.right, &f->left, &f->right);
    });
    std::printf("noise seed %llu: pinhole t_err %.3f %% (%d failed), CAHVOR raw rectified t_err "
                "%.3f %% (%d failed)\n",
                static_cast<unsigned long long>(seed), p.t_err_pct, p.failed, c.t_err_pct, c.failed);
    EXPECT_EQ(c.failed, 0);
    pinhole += p.t_err_pct / seeds.size();
    cahvor += c.t_err_pct / seeds.size();
  }
  std::printf("drive %d frames, best.yaml, mean of 8 seeds: pinhole t_err %.3f %%, CAHVOR %.3f %% "
              "(%+.1f %%); rectified fx %.2f cx %.2f cy %.2f\n",
              kFrames, pinhole, cahvor, 100.0 * (cahvor - pinhole) / pinhole, rect->camera().fx,
              rect->camera().cx, rect->camera().cy);
  // Within 10 %: not worse than the pinhole by more than a tenth. (Better is
  // allowed: the two resamplings low-pass the pixel noise.)
  EXPECT_LE(cahvor, 1.10 * pinhole);
}

}  // namespace
}  // namespace vo
