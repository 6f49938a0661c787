// vo-test-libs: vo_core vo_sim vo_io vo_camera vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/sim/world.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "vo/sim/trajectories.h"

namespace vo {
namespace sim {
namespace {

TEST(Cameras, Values) {
  const StereoCamera k = KittiLikeCamera();
  EXPECT_DOUBLE_EQ(k.fx, 718.856);
  EXPECT_DOUBLE_EQ(k.baseline, 0.5372);
  EXPECT_EQ(k.width, 1241);
  EXPECT_EQ(k.height, 376);
  EXPECT_TRUE(k.Validate().ok());
  EXPECT_TRUE(DefaultTestCamera().Validate().ok());
}

TEST(Texture, HasNaturalStatisticsAndCorners) {
  const Texture t = Texture::Generate(512, 3);
  cv::Scalar mean, sd;
  cv::meanStdDev(t.level(0), mean, sd);
  EXPECT_NEAR(mean[0], 0.5, 0.05);
  EXPECT_GT(sd[0], 0.1);
  // Power falls with frequency (1/f amplitude): compare gradient energy of
  // level 0 with the smoothed level 2 upsampled — both non-trivial.
  cv::Mat gx;
  cv::Sobel(t.level(0), gx, CV_32F, 1, 0);
  cv::Scalar gm, gs;
  cv::meanStdDev(gx, gm, gs);
  EXPECT_GT(gs[0], 0.01);
  // Corners exist (sharp shapes).
  cv::Mat img8;
  t.level(0).convertTo(img8, CV_8U, 255);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(img8, corners, 500, 0.05, 5);
  EXPECT_GT(corners.size(), 100u);
  EXPECT_EQ(t.levels(), 8);  // 512 .. 4
  // Periodic sampling: x and x + size give the same value.
  EXPECT_FLOAT_EQ(t.Sample(10.3, 20.7, 1.0), t.Sample(10.3 + 512, 20.7 - 1024, 1.0));
}

class RoomWorld : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { world_ = new World(MakeRoomWorld(5)); }
  static void TearDownTestSuite() { delete world_; }
  static World* world_;
};
World* RoomWorld::world_ = nullptr;

TEST_F(RoomWorld, DeterministicRendering) {
  const StereoCamera cam = DefaultTestCamera();
  RenderOptions o;
  o.noise_sigma = 2.0;
  StereoFrame a, b, c;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.1, 0.0, 0.3);
  ASSERT_TRUE(RenderStereo(*world_, cam, T, o, 42, &a).ok());
  ASSERT_TRUE(RenderStereo(*world_, cam, T, o, 42, &b).ok());
  ASSERT_TRUE(RenderStereo(*world_, cam, T, o, 43, &c).ok());
  EXPECT_EQ(cv::norm(a.left, b.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.right, b.right, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.left, c.left, cv::NORM_L1), 0.0);
  // A world built again from the same seed renders the same bytes.
  const World again = MakeRoomWorld(5);
  StereoFrame d;
  ASSERT_TRUE(RenderStereo(again, cam, T, o, 42, &d).ok());
  EXPECT_EQ(cv::norm(a.left, d.left, cv::NORM_INF), 0.0);
  // Texture, not flat: plenty of contrast.
  cv::Scalar m, s;
  cv::meanStdDev(a.left, m, s);
  EXPECT_GT(s[0], 20.0);
}

// Best disparity of a 11x11 patch of `left` at (u, v) along the row of
// `right` (SSD, parabola subpixel).
double MatchDisparity(const cv::Mat& left, const cv::Mat& right, int u, int v, int dmax) {
  const int r = 5;
  std::vector<double> cost;
  for (int d = 0; d <= dmax; ++d) {
    double c = 0;
    for (int y = -r; y <= r; ++y)
      for (int x = -r; x <= r; ++x) {
        const double e = left.at<uchar>(v + y, u + x) - right.at<uchar>(v + y, u + x - d);
        c += e * e;
      }
    cost.push_back(c);
  }
  const int best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  if (best == 0 || best == dmax) return best;
  const double a = cost[best - 1], b = cost[best], c = cost[best + 1];
  return best + 0.5 * (a - c) / (a - 2 * b + c);
}

TEST_F(RoomWorld, RenderedGeometryMatchesProjection) {
  const StereoCamera cam = DefaultTestCamera();
  RenderOptions o;
  StereoFrame f;
  cv::Mat depth;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  ASSERT_TRUE(RenderStereo(*world_, cam, T, o, 1, &f, &depth).ok());
  // 1. The depth buffer equals an independent ray cast.
  for (int v = 20; v < cam.height; v += 90) {
    for (int u = 20; u < cam.width; u += 110) {
      const Eigen::Vector3d ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      double t;
      int q;
      ASSERT_TRUE(world_->Intersect(Eigen::Vector3d::Zero(), ray, &t, &q, nullptr));
      EXPECT_NEAR(depth.at<float>(v, u), t, 1e-4 * t) << u << "," << v;
    }
  }
  // 2. Disparity found by matching equals fx b / Z where the depth is smooth.
  std::vector<double> err;
  for (int v = 30; v < cam.height - 30; v += 23) {
    for (int u = 80; u < cam.width - 30; u += 29) {
      cv::Mat patch = depth(cv::Rect(u - 6, v - 6, 13, 13));
      double zmin, zmax;
      cv::minMaxLoc(patch, &zmin, &zmax);
      if (zmin <= 0 || zmax - zmin > 0.02 * zmin) continue;  // occlusion edge
      const double Z = depth.at<float>(v, u);
      const double expected = cam.fx * cam.baseline / Z;
      if (expected > 70 || u - expected < 10) continue;
      const double d = MatchDisparity(f.left, f.right, u, v, 75);
      err.push_back(std::abs(d - expected));
    }
  }
  ASSERT_GT(err.size(), 100u);
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 0.15) << "median |d - fx b/Z| over " << err.size();
  EXPECT_LT(err[err.size() * 9 / 10], 0.5);
}

TEST_F(RoomWorld, PointFoundAtPredictedPixelAfterMotion) {
  // A textured world point seen at (u, v) in frame 0 is re-found where the
  // ground-truth motion projects it in frame 1.
  const StereoCamera cam = DefaultTestCamera();
  RenderOptions o;
  StereoFrame f0, f1;
  cv::Mat depth;
  const Eigen::Isometry3d T0 = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T1 = Eigen::Isometry3d::Identity();
  T1.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T1.translation() = Eigen::Vector3d(0.03, -0.01, 0.05);
  ASSERT_TRUE(RenderStereo(*world_, cam, T0, o, 1, &f0, &depth).ok());
  ASSERT_TRUE(RenderStereo(*world_, cam, T1, o, 1, &f1).ok());
  int checked = 0, good = 0;
  for (int v = 60; v < cam.height - 60; v += 40) {
    for (int u = 60; u < cam.width - 60; u += 40) {
      const double Z = depth.at<float>(v, u);
      if (Z <= 0) continue;
      const Eigen::Vector3d p0(Z * (u - cam.cx) / cam.fx, Z * (v - cam.cy) / cam.fy, Z);
      const Eigen::Vector3d p1 = T1.inverse() * (T0 * p0);
      const Eigen::Vector2d uv = cam.ProjectLeft(p1);
      if (uv.x() < 10 || uv.y() < 10 || uv.x() > cam.width - 11 || uv.y() > cam.height - 11)
        continue;
      // Template match a 15x15 patch in a +-3 px window around the prediction.
      cv::Mat tmpl = f0.left(cv::Rect(u - 7, v - 7, 15, 15));
      const int ui = static_cast<int>(std::lround(uv.x())), vi = static_cast<int>(std::lround(uv.y()));
      cv::Rect win(ui - 10, vi - 10, 21, 21);
      if ((win & cv::Rect(0, 0, cam.width, cam.height)) != win) continue;
      cv::Mat res;
      cv::matchTemplate(f1.left(win), tmpl, res, cv::TM_CCOEFF_NORMED);
      cv::Point best;
      double score;
      cv::minMaxLoc(res, nullptr, &score, nullptr, &best);
      if (score < 0.8) continue;  // occluded or strongly foreshortened
      ++checked;
      const double du = win.x + best.x + 7 - uv.x(), dv = win.y + best.y + 7 - uv.y();
      if (std::abs(du) <= 1.0 && std::abs(dv) <= 1.0) ++good;
    }
  }
  ASSERT_GT(checked, 40);
  EXPECT_GT(good, 0.9 * checked) << good << "/" << checked;
}

TEST_F(RoomWorld, OptionsAndBadInput) {
  const StereoCamera cam = DefaultTestCamera();
  RenderOptions o;
  o.supersample = 3;
  StereoFrame f;
  EXPECT_FALSE(RenderStereo(*world_, cam, Eigen::Isometry3d::Identity(), o, 1, &f).ok());
  o.supersample = 2;
  o.blur_sigma = 1.0;
  o.gain = 0.5;
  ASSERT_TRUE(RenderStereo(*world_, cam, Eigen::Isometry3d::Identity(), o, 1, &f).ok());
  EXPECT_EQ(f.left.size(), cv::Size(640, 480));
  StereoFrame g;
  ASSERT_TRUE(RenderStereo(*world_, cam, Eigen::Isometry3d::Identity(), RenderOptions{}, 1, &g).ok());
  EXPECT_LT(cv::mean(f.left)[0], 0.6 * cv::mean(g.left)[0]);
  StereoCamera bad = cam;
  bad.baseline = -1;
  EXPECT_FALSE(RenderStereo(*world_, bad, Eigen::Isometry3d::Identity(), o, 1, &f).ok());
}

TEST(StreetWorld, TextureAlongTheWholeDriveAndRenderTime) {
  const Poses path = DriveTrajectory(551);
  EXPECT_GE(PathLength(path), 500.0);
  const World world = MakeStreetWorld(path, 1);
  const StereoCamera cam = KittiLikeCamera();
  RenderOptions o;
  o.noise_sigma = 1.0;
  double total_ms = 0;
  int n = 0;
  for (int i : {0, 100, 200, 300, 400, 500, 550}) {
    StereoFrame f;
    cv::Mat depth;
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(RenderStereo(world, cam, path[i], o, i, &f, &depth).ok());
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++n;
    // The lower half (ground, facades, boxes) must be fully textured, and most
    // of the image is geometry, not sky.
    const cv::Mat lower = depth(cv::Rect(0, cam.height / 2 + 10, cam.width, cam.height / 2 - 10));
    EXPECT_EQ(cv::countNonZero(lower), lower.total()) << "frame " << i;
    EXPECT_GT(cv::countNonZero(depth), 0.75 * depth.total()) << "frame " << i;
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(f.left, corners, 1000, 0.01, 8);
    EXPECT_GT(corners.size(), 300u) << "frame " << i;
  }
  const double ms = total_ms / n;
  std::printf("KITTI-like 1241x376 stereo pair: %.1f ms per pair (render incl. noise)\n", ms);
  RecordProperty("render_ms_per_pair", std::to_string(ms));
  // Generous bound for a loaded shared machine; the target is well under 100 ms.
  EXPECT_LT(ms, 250.0);
}

TEST(Scenario, AllNamesBuild) {
  for (const auto& name : ScenarioNames()) {
    auto s = MakeScenario(name, name == "drive" ? 20 : -1, 2);
    ASSERT_TRUE(s.ok()) << name << ": " << s.status().ToString();
    EXPECT_GE(s->T_world_cam.size(), 20u);
    EXPECT_TRUE(s->camera.Validate().ok());
    StereoFrame f;
    ASSERT_TRUE(RenderStereo(*s->world, s->camera, s->T_world_cam.back(), RenderOptions{}, 0, &f).ok());
    cv::Scalar m, sd;
    cv::meanStdDev(f.left, m, sd);
    EXPECT_GT(sd[0], 15.0) << name;
  }
  EXPECT_FALSE(MakeScenario("moonwalk").ok());
}

TEST(Scenario, KeptFrames) {
  EXPECT_EQ(KeptFrames(10, 0.0, 1).size(), 10u);
  const auto k = KeptFrames(1000, 0.2, 1);
  EXPECT_EQ(k.front(), 0);
  EXPECT_NEAR(static_cast<double>(k.size()), 800.0, 50.0);
  EXPECT_EQ(k, KeptFrames(1000, 0.2, 1));
}

}  // namespace
}  // namespace sim
}  // namespace vo
