// vo-test-libs: vo_core vo_detector_fast_grid vo_detector_fast9 vo_detector_blur_measure vo_detector_brief vo_detector_gaussian_u8
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The noise-corrected blur measure behind fast_grid's detect_level "auto"
// (src/detector/blur_measure.h) and the level it makes the detector choose.
#include "detector/blur_measure.h"

#include <cstdlib>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/data_dir.h"
#include "vo/detector/fast_grid.h"
#include "vo/frame_state.h"

namespace vo {
namespace internal {
namespace {

std::string DataDir() { return testing::SharedDataDir(); }

// `img` blurred by a Gaussian of `blur` px (0: none) plus white Gaussian noise
// of `noise` grey levels, rounded to 8 bits, as vo_simulate's nuisances.
cv::Mat Degrade(const cv::Mat& img, double blur, double noise, unsigned seed) {
  cv::Mat f;
  img.convertTo(f, CV_32F);
  if (blur > 0) cv::GaussianBlur(f, f, cv::Size(0, 0), blur, blur, cv::BORDER_REFLECT);
  if (noise > 0) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> n(0.0f, static_cast<float>(noise));
    for (int r = 0; r < f.rows; ++r) {
      float* p = f.ptr<float>(r);
      for (int c = 0; c < f.cols; ++c) p[c] += n(rng);
    }
  }
  cv::Mat out;
  f.convertTo(out, CV_8U);
  return out;
}

std::vector<cv::Mat> Pyramid(const cv::Mat& img, int levels) {
  std::vector<cv::Mat> p;
  BuildPyramid(img, levels, &p);
  return p;
}

TEST(BlurMeasure, NoiseDifferenceGainMatchesPyrDownOfWhiteNoise) {
  // White noise of sigma 20 around 128 (no clipping): the measured mean squared
  // difference per level over sigma^2 is the gain, to sampling error (~2 %).
  cv::Mat noise = Degrade(cv::Mat(1024, 1024, CV_8UC1, cv::Scalar(128)), 0.0, 20.0, 3);
  std::vector<cv::Mat> p = Pyramid(noise, 3);
  for (int l = 0; l < 3; ++l) {
    const double measured = MeanSquaredDifference(p[static_cast<std::size_t>(l)]);
    const double predicted = NoiseDifferenceGain(l) * 400.0 + (l > 0 ? 2.0 / 12 : 1.0 / 6);
    EXPECT_NEAR(measured / predicted, 1.0, 0.08) << "level " << l;
  }
  EXPECT_DOUBLE_EQ(NoiseDifferenceGain(0), 2.0);
  EXPECT_NEAR(NoiseDifferenceGain(1), 84.0 * 70.0 / 65536.0, 1e-12);  // [-1 -4 -5 0 5 4 1], [1 4 6 4 1]
}

TEST(BlurMeasure, NoiseSigmaOnASmoothImage) {
  cv::Mat ramp(400, 600, CV_8UC1);
  for (int r = 0; r < ramp.rows; ++r) {
    for (int c = 0; c < ramp.cols; ++c) ramp.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(60 + c / 5);
  }
  EXPECT_LT(EstimateNoiseSigma(ramp), 0.5);
  EXPECT_NEAR(EstimateNoiseSigma(Degrade(ramp, 0.0, 4.0, 1)), 4.0, 0.3);
  EXPECT_EQ(EstimateNoiseSigma(cv::Mat()), 0.0);
  EXPECT_EQ(EstimateNoiseSigma(cv::Mat(2, 2, CV_8UC1, cv::Scalar(1))), 0.0);
  EXPECT_TRUE(BlurRatios({}).empty());
}

// On a real image: sharp and noisy frames stay at level 0, 3 px blur (with or
// without 4 DN noise) moves up, 1.5 px blur stays (level 1 measured worse
// there: docs/results.md "Session 6").
TEST(BlurMeasure, KittiFrameRatiosAndAutoLevel) {
  const std::string path = DataDir() + "/kitti-06-000-050/image_0/000003.png";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs " << path;
  const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  struct Case {
    double blur, noise;
    double q_lo, q_hi;
    int level;
  };
  const Case cases[] = {{0, 0, 0.8, 1.3, 0}, {0, 4, 0.8, 1.3, 0}, {1.5, 0, 1.5, 1.78, 0},
                        {1.5, 4, 1.45, 1.78, 0}, {3, 0, 1.82, 2.0, 1}, {3, 4, 1.82, 2.0, 1}};
  for (const Case& c : cases) {
    const cv::Mat d = Degrade(img, c.blur, c.noise, 11);
    const std::vector<double> q = BlurRatios(Pyramid(d, 2));
    ASSERT_EQ(q.size(), 1u);
    EXPECT_GE(q[0], c.q_lo) << "blur " << c.blur << " noise " << c.noise;
    EXPECT_LE(q[0], c.q_hi) << "blur " << c.blur << " noise " << c.noise;
    // Without the noise correction 4 DN hides a 3 px blur (the reason for it).
    if (c.blur == 3 && c.noise == 4) {
      const std::vector<cv::Mat> p = Pyramid(d, 2);
      EXPECT_LT(std::sqrt(MeanSquaredDifference(p[1]) / MeanSquaredDifference(p[0])), 1.2);
    }
    FastGridOptions o;
    o.detect_level = -1;
    auto det = MakeFastGridDetector(o);
    ASSERT_TRUE(det.ok());
    FeatureSet fs;
    const std::vector<cv::Mat> p = Pyramid(d, (*det)->RequiredPyramidLevels());
    ASSERT_EQ(p.size(), 2u);  // max_level 1 by default
    ASSERT_TRUE((*det)->Detect(p, ImageSide::kLeft, {}, &fs).ok());
    EXPECT_EQ((*det)->detect_level(), c.level) << "blur " << c.blur << " noise " << c.noise;
    for (const Feature2D& f : fs.features) {
      ASSERT_GE(f.uv.x(), 0.0);
      ASSERT_LT(f.uv.x(), img.cols);
    }
  }
}

}  // namespace
}  // namespace internal
}  // namespace vo

namespace vo {
namespace internal {
namespace {

// Hysteresis of detect_level auto: a 3 px blurred + noisy frame sequence whose
// q_0 dips to ~1.75 now and then stays at level 1 once there; it enters level
// 1 only above auto_blur_ratio.
TEST(BlurMeasure, AutoLevelKeepsItsLevelThroughDips) {
  const std::string path = DataDir() + "/kitti-06-000-050/image_0/000003.png";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs " << path;
  const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  FastGridOptions o;
  o.detect_level = -1;
  auto det = MakeFastGridDetector(o);
  ASSERT_TRUE(det.ok());
  const cv::Mat blurred = Degrade(img, 3.0, 4.0, 5);   // q_0 > 1.8
  const cv::Mat dip = Degrade(img, 2.0, 4.0, 6);       // between down and up
  const double q_dip = BlurRatios(Pyramid(dip, 2))[0];
  ASSERT_GT(q_dip, o.auto_blur_ratio_down) << "pick another blur for the dip";
  ASSERT_LT(q_dip, o.auto_blur_ratio) << "pick another blur for the dip";
  FeatureSet fs;
  // From level 0 the dip does not enter level 1 ...
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE((*det)->Detect(Pyramid(dip, 2), ImageSide::kLeft, {}, &fs).ok());
    EXPECT_EQ((*det)->detect_level(), 0);
  }
  // ... three blurred frames do, and then the dips keep it there.
  for (int i = 0; i < 3; ++i) ASSERT_TRUE((*det)->Detect(Pyramid(blurred, 2), ImageSide::kLeft, {}, &fs).ok());
  EXPECT_EQ((*det)->detect_level(), 1);
  EXPECT_EQ(fs.level, 1);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE((*det)->Detect(Pyramid(dip, 2), ImageSide::kLeft, {}, &fs).ok());
    EXPECT_EQ((*det)->detect_level(), 1) << "dip " << i << " q " << q_dip;
  }
  // A sharp image brings it back after 3 frames.
  for (int i = 0; i < 3; ++i) ASSERT_TRUE((*det)->Detect(Pyramid(img, 2), ImageSide::kLeft, {}, &fs).ok());
  EXPECT_EQ((*det)->detect_level(), 0);
  EXPECT_EQ(fs.level, 0);
}

}  // namespace
}  // namespace internal
}  // namespace vo
