// vo-test-libs: vo_core vo_detector_gaussian_u8
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// BRIEF's own Gaussian (src/detector/gaussian_u8.h) against cv::GaussianBlur:
// the same bytes on real frames, noise, edges, odd sizes and ROIs, for the
// BRIEF kernel and others; the fast path is in use for the default sigma.
#include "detector/gaussian_u8.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/data_dir.h"

namespace vo {
namespace internal {
namespace {

std::string DataDir() { return testing::SharedDataDir(); }

int BriefKernel(double sigma) { return 2 * static_cast<int>(std::ceil(3.0 * sigma)) + 1; }

// Number of bytes where the own filter and OpenCV's differ.
int Differences(const cv::Mat& img, double sigma) {
  const int k = BriefKernel(sigma);
  cv::Mat want, got;
  cv::GaussianBlur(img, want, cv::Size(k, k), sigma, sigma, cv::BORDER_REFLECT_101);
  GaussianBlurU8::For(k, sigma).Apply(img, &got);
  if (want.size() != got.size() || want.type() != got.type()) return -1;
  return cv::countNonZero(want != got);
}

TEST(GaussianBlurU8, TheBriefKernelTakesTheFastPath) {
  const GaussianBlurU8& g = GaussianBlurU8::For(13, 2.0);
  EXPECT_TRUE(g.exact()) << "OpenCV's 8-bit Gaussian changed: the own filter no longer "
                            "reproduces it and every call falls back to cv::GaussianBlur";
  int sum = 0;
  for (int t : g.taps()) sum += t;
  EXPECT_EQ(sum, 256);
  ASSERT_EQ(g.taps().size(), 13u);
  EXPECT_EQ(g.taps()[6], 52);  // sigma 2: 1 2 7 16 31 45 52 45 31 16 7 2 1
}

TEST(GaussianBlurU8, EqualsOpenCvOnKittiFrames) {
  for (const char* name : {"image_0/000000.png", "image_1/000000.png", "image_0/000049.png"}) {
    const std::string path = DataDir() + "/kitti-06-000-050/" + name;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs " << path;
    const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty()) << path;
    EXPECT_EQ(Differences(img, 2.0), 0) << path;
  }
}

TEST(GaussianBlurU8, EqualsOpenCvOnNoiseEdgesSizesAndRois) {
  cv::RNG rng(7);
  for (const double sigma : {1.0, 1.5, 2.0, 3.0}) {
    for (const cv::Size size : {cv::Size(1, 1), cv::Size(5, 40), cv::Size(12, 13),
                                cv::Size(13, 13), cv::Size(14, 31), cv::Size(33, 17),
                                cv::Size(257, 19), cv::Size(1241, 376)}) {
      cv::Mat img(size, CV_8U);
      rng.fill(img, cv::RNG::UNIFORM, 0, 256);
      // Saturated blocks and hard edges: the extremes of the fixed-point range.
      img(cv::Rect(0, 0, (size.width + 1) / 2, (size.height + 1) / 2)).setTo(255);
      img(cv::Rect(size.width / 2, size.height / 2, size.width - size.width / 2,
                   size.height - size.height / 2)).setTo(0);
      EXPECT_EQ(Differences(img, sigma), 0) << "sigma " << sigma << " size " << size;
      if (size.width > 4 && size.height > 4) {  // a non-continuous source
        const cv::Mat roi = img(cv::Rect(1, 2, size.width - 3, size.height - 4));
        EXPECT_EQ(Differences(roi, sigma), 0) << "roi of " << size << ", sigma " << sigma;
      }
    }
  }
}

// Rows with padding (external data, step > width): not a submatrix, so the
// own filter runs; OpenCV reflects at the image's edges as for any Mat.
TEST(GaussianBlurU8, EqualsOpenCvOnPaddedRowsOfExternalData) {
  const int w = 301, h = 57, step = 320;
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(step * h));
  cv::RNG rng(9);
  for (auto& b : buf) b = static_cast<std::uint8_t>(rng.uniform(0, 256));
  const cv::Mat img(h, w, CV_8U, buf.data(), step);
  ASSERT_FALSE(img.isContinuous());
  ASSERT_FALSE(img.isSubmatrix());
  EXPECT_EQ(Differences(img, 2.0), 0);
}

TEST(GaussianBlurU8, ANonPositiveSigmaFallsBackToOpenCv) {
  EXPECT_FALSE(GaussianBlurU8::For(13, 0.0).exact());
  EXPECT_FALSE(GaussianBlurU8::For(13, NAN).exact());
  EXPECT_FALSE(GaussianBlurU8::For(13, -2.0).exact());
}

TEST(GaussianBlurU8, InPlaceFallsBackAndStaysCorrect) {
  cv::Mat img(40, 50, CV_8U);
  cv::RNG(3).fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::Mat want;
  cv::GaussianBlur(img, want, cv::Size(13, 13), 2.0, 2.0, cv::BORDER_REFLECT_101);
  cv::Mat same = img;  // shares img's data
  GaussianBlurU8::For(13, 2.0).Apply(img, &same);
  EXPECT_EQ(cv::countNonZero(want != same), 0);
}

}  // namespace
}  // namespace internal
}  // namespace vo
