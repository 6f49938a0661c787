// vo-test-libs: vo_objects
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// src/tracker/bilinear.h: the one-neighbourhood sample with gradient gives the
// five-sample values bit for bit (the homography tracker's output depends on
// it), everywhere including the borders, and reads nothing outside the image.
#include "tracker/bilinear.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace vo {
namespace internal {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

TEST(Bilinear, OneNeighbourhoodEqualsFiveSamplesBitForBit) {
  cv::RNG rng(20261222);
  std::mt19937_64 gen(20261222);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  int interior = 0, compared = 0;
  for (const cv::Size size :
       {cv::Size(1241, 376), cv::Size(5, 5), cv::Size(2, 7), cv::Size(9, 4)}) {
    // A submatrix, so rows have a stride larger than the width.
    cv::Mat parent(size.height + 4, size.width + 6, CV_8U);
    rng.fill(parent, cv::RNG::UNIFORM, 0, 256);
    const cv::Mat img = parent(cv::Rect(3, 2, size.width, size.height));
    for (int k = 0; k < 20000; ++k) {
      // Positions from 2 px outside to 2 px beyond with every mantissa bit
      // used, whole pixels, and just below a power of two (where x + 1
      // rounds: the case a 32-bit generator never produces).
      double x = uniform(gen) * (size.width + 3.0) - 2.0;
      double y = uniform(gen) * (size.height + 3.0) - 2.0;
      if (k % 7 == 0) x = std::floor(x);
      if (k % 11 == 0) y = std::floor(y);
      if (k % 3 == 0) x = std::ldexp(1.0, 1 + static_cast<int>(gen() % 10)) - uniform(gen);
      if (k % 4 == 0) y = std::ldexp(1.0, 1 + static_cast<int>(gen() % 8)) - uniform(gen);
      double v1 = 0, gx1 = 0, gy1 = 0, v2 = 0, gx2 = 0, gy2 = 0;
      const bool ok1 = SampleWithGradient(img, x, y, &v1, &gx1, &gy1);
      const bool ok2 = SampleWithGradientFromFive(img, x, y, &v2, &gx2, &gy2);
      ASSERT_EQ(ok1, ok2) << x << " " << y << " in " << size;
      if (!ok1) continue;
      ++compared;
      if (x >= 1.0 && y >= 1.0 && x < img.cols - 3 && y < img.rows - 3) ++interior;
      ASSERT_TRUE(SameBits(v1, v2) && SameBits(gx1, gx2) && SameBits(gy1, gy2))
          << x << " " << y << ": " << v1 << " " << v2 << ", " << gx1 << " " << gx2 << ", " << gy1
          << " " << gy2;
    }
  }
  EXPECT_GT(interior, 15000);      // the one-neighbourhood path was exercised
  EXPECT_GT(compared - interior, 500);  // and the border path
}

TEST(Bilinear, GradientOfARampIsItsSlope) {
  cv::Mat img(20, 30, CV_8U);
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      img.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(3 * c + 2 * r);
    }
  }
  double v, gx, gy;
  ASSERT_TRUE(SampleWithGradient(img, 10.25, 7.5, &v, &gx, &gy));
  EXPECT_DOUBLE_EQ(v, 3 * 10.25 + 2 * 7.5);
  EXPECT_DOUBLE_EQ(gx, 3.0);
  EXPECT_DOUBLE_EQ(gy, 2.0);
  EXPECT_FALSE(SampleWithGradient(img, 0.5, 7.0, &v, &gx, &gy));  // x - 1 is outside
  EXPECT_FALSE(Bilinear(img, 29.01, 3.0, &v));
}

}  // namespace
}  // namespace internal
}  // namespace vo
