// vo-test-libs: vo_core vo_sim vo_io vo_camera vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// sim::DegradeStereo: the renderer's nuisances (gain jitter, blur, noise) on
// real images (vo_run --kitti ... --noise/--blur/--gain-jitter).
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "vo/frame_state.h"
#include "vo/sim/world.h"

namespace vo {
namespace sim {
namespace {

StereoFrame Flat(int value) {
  StereoFrame f;
  f.left = cv::Mat(120, 160, CV_8UC1, cv::Scalar(value));
  f.right = cv::Mat(120, 160, CV_8UC1, cv::Scalar(value));
  return f;
}

TEST(DegradeStereo, NoNuisanceIsTheIdentity) {
  StereoFrame f = Flat(0);
  cv::randu(f.left, 0, 256);
  cv::randu(f.right, 0, 256);
  const cv::Mat l = f.left.clone(), r = f.right.clone();
  ASSERT_TRUE(DegradeStereo(RenderOptions(), 7, &f).ok());
  EXPECT_EQ(cv::norm(f.left, l, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(f.right, r, cv::NORM_INF), 0.0);
}

TEST(DegradeStereo, NoiseGainAndBlurAsAsked) {
  RenderOptions o;
  o.noise_sigma = 4.0;
  StereoFrame f = Flat(128);
  const cv::Mat shared = f.left;  // the source's buffer must stay untouched
  ASSERT_TRUE(DegradeStereo(o, 3, &f).ok());
  EXPECT_EQ(cv::norm(shared, cv::Mat(120, 160, CV_8UC1, cv::Scalar(128)), cv::NORM_INF), 0.0);
  cv::Scalar mean, sd;
  cv::meanStdDev(f.left, mean, sd);
  EXPECT_NEAR(mean[0], 128.0, 0.2);
  EXPECT_NEAR(sd[0], std::sqrt(16.0 + 1.0 / 12), 0.15);
  EXPECT_GT(cv::norm(f.left, f.right, cv::NORM_L1), 0.0);  // independent noise per camera

  // Gain jitter: one gain for the pair, from the frame's seed; a rerun is the same.
  RenderOptions g;
  g.gain_jitter = 0.15;
  StereoFrame a = Flat(200), b = Flat(200);
  ASSERT_TRUE(DegradeStereo(g, 11, &a).ok());
  ASSERT_TRUE(DegradeStereo(g, 11, &b).ok());
  EXPECT_EQ(cv::norm(a.left, b.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.left, a.right, cv::NORM_INF), 0.0);
  EXPECT_NEAR(a.left.at<std::uint8_t>(5, 5), std::round(200 * FrameGain(g, 11)), 0.51);
  EXPECT_LE(std::abs(a.left.at<std::uint8_t>(5, 5) - 200), 30);

  // Blur: a step edge spreads as a Gaussian of the given sigma.
  RenderOptions bl;
  bl.blur_sigma = 3.0;
  StereoFrame e = Flat(50);
  e.left(cv::Rect(80, 0, 80, 120)).setTo(250);
  e.right = e.left.clone();
  ASSERT_TRUE(DegradeStereo(bl, 1, &e).ok());
  // One sigma left of the edge at x = 79.5: 50 + 200 * Phi(-1) = 81.7.
  EXPECT_NEAR(e.left.at<std::uint8_t>(60, 77), 50 + 200 * 0.1587 * 1.0, 12.0);
  EXPECT_NEAR(e.left.at<std::uint8_t>(60, 80) + e.left.at<std::uint8_t>(60, 79), 300.0, 2.0);
}

TEST(DegradeStereo, BadInputIsAStatus) {
  StereoFrame f;
  EXPECT_FALSE(DegradeStereo(RenderOptions(), 1, &f).ok());
  StereoFrame g = Flat(1);
  g.right = cv::Mat(120, 160, CV_16UC1, cv::Scalar(1));
  const Status s = DegradeStereo(RenderOptions(), 1, &g);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("right"), std::string::npos) << s.message();
  RenderOptions bad;
  bad.gain_jitter = 1.5;
  StereoFrame h = Flat(1);
  EXPECT_FALSE(DegradeStereo(bad, 1, &h).ok());
}

// The pyramid coordinate convention of frame_state.h: a level-0 ramp u reads
// u / 2^k at level k (the old (u + 0.5) / 2^k - 0.5 would read 0.25 px off).
TEST(PyramidConvention, Level0ToLevelMatchesPyrDown) {
  cv::Mat ramp(64, 256, CV_8UC1);
  for (int r = 0; r < ramp.rows; ++r) {
    for (int c = 0; c < ramp.cols; ++c) ramp.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(c);
  }
  std::vector<cv::Mat> p;
  BuildPyramid(ramp, 3, &p);
  for (int k = 1; k < 3; ++k) {
    for (int x = 8; x < p[k].cols - 8; x += 5) {
      // The level-k pixel x holds the level-0 value at LevelToLevel0(x, k).
      EXPECT_NEAR(p[k].at<std::uint8_t>(10, x), LevelToLevel0(static_cast<double>(x), k), 0.51)
          << "level " << k << " x " << x;
      EXPECT_DOUBLE_EQ(Level0ToLevel(LevelToLevel0(static_cast<double>(x), k), k), x);
    }
  }
  EXPECT_EQ(Level0ToLevel(Eigen::Vector2d(8, 4), 2), Eigen::Vector2d(2, 1));
}

}  // namespace
}  // namespace sim
}  // namespace vo
