// vo-test-libs: vo_core vo_detector_brief vo_detector_gaussian_u8
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/descriptor/brief.h"

#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace vo {
namespace {

cv::Mat Texture(int w, int h, unsigned seed) {
  cv::Mat img(h, w, CV_8UC1);
  std::mt19937 rng(seed);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) img.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(rng() >> 24);
  }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5);
  cv::normalize(img, img, 0, 255, cv::NORM_MINMAX);
  return img;
}

std::vector<Feature2D> Grid(int w, int h, int margin, int step) {
  std::vector<Feature2D> f;
  for (int v = margin; v < h - margin; v += step) {
    for (int u = margin; u < w - margin; u += step) {
      Feature2D x;
      x.uv = Eigen::Vector2d(u, v);
      f.push_back(x);
    }
  }
  return f;
}

TEST(Brief, HammingDistanceCountsBits) {
  std::uint8_t a[kBriefBytes] = {0}, b[kBriefBytes] = {0};
  EXPECT_EQ(HammingDistance(a, b), 0);
  b[0] = 0xFF;
  b[31] = 0x01;
  b[17] = 0x10;
  EXPECT_EQ(HammingDistance(a, b), 10);
  std::memset(b, 0xFF, sizeof(b));
  EXPECT_EQ(HammingDistance(a, b), 256);
}

// Every count of rows (the vector build's steps of 4 and its tail) against
// bit-by-bit counts of random descriptors.
TEST(Brief, HammingDistancesOfManyRowsCountBits) {
  std::mt19937 rng(20261224);
  std::vector<std::uint8_t> bytes(kBriefBytes * 41);
  for (std::uint8_t& b : bytes) b = static_cast<std::uint8_t>(rng());
  std::memset(bytes.data() + kBriefBytes * 3, 0xFF, kBriefBytes);  // one all-ones row
  const std::uint8_t* query = bytes.data() + kBriefBytes * 40;
  for (int n = 0; n <= 40; ++n) {
    std::vector<const std::uint8_t*> rows;
    for (int k = 0; k < n; ++k) rows.push_back(bytes.data() + kBriefBytes * ((k * 7) % 40));
    std::vector<int> got(static_cast<std::size_t>(n) + 1, -1);
    HammingDistances(query, rows.data(), n, got.data());
    for (int k = 0; k < n; ++k) {
      int want = 0;
      for (int i = 0; i < kBriefBytes; ++i) {
        for (int bit = 0; bit < 8; ++bit) want += ((rows[k][i] ^ query[i]) >> bit) & 1;
      }
      EXPECT_EQ(got[static_cast<std::size_t>(k)], want) << "n " << n << " row " << k;
    }
    EXPECT_EQ(got[static_cast<std::size_t>(n)], -1) << "wrote past n = " << n;
  }
}

TEST(Brief, PatternIsSeededAndValid) {
  BriefOptions o;
  auto a = BriefExtractor::Create(o), b = BriefExtractor::Create(o);
  o.seed = 99;
  auto c = BriefExtractor::Create(o);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  ASSERT_EQ(a->pattern().size(), 256u);
  int same_ab = 0, same_ac = 0;
  for (int i = 0; i < 256; ++i) {
    const auto& p = a->pattern()[i];
    const auto& q = b->pattern()[i];
    const auto& r = c->pattern()[i];
    same_ab += (p.du1 == q.du1 && p.dv1 == q.dv1 && p.du2 == q.du2 && p.dv2 == q.dv2);
    same_ac += (p.du1 == r.du1 && p.dv1 == r.dv1 && p.du2 == r.du2 && p.dv2 == r.dv2);
    for (int v : {p.du1, p.dv1, p.du2, p.dv2}) EXPECT_LT(std::abs(v), a->border());
  }
  EXPECT_EQ(same_ab, 256);
  EXPECT_LT(same_ac, 32);
  BriefOptions bad;
  bad.patch_size = 8;
  EXPECT_FALSE(BriefExtractor::Create(bad).ok());
}

TEST(Brief, IdenticalShiftedNoisyAndUnrelated) {
  auto ex = BriefExtractor::Create();
  ASSERT_TRUE(ex.ok());
  const cv::Mat img = Texture(320, 240, 1);
  const cv::Mat other = Texture(320, 240, 2);
  // Slightly shifted copy (1 px right) plus Gaussian noise sigma 4 grey levels.
  cv::Mat shifted(img.size(), CV_8UC1, cv::Scalar(0));
  img(cv::Rect(0, 0, img.cols - 1, img.rows)).copyTo(shifted(cv::Rect(1, 0, img.cols - 1, img.rows)));
  cv::Mat noise(img.size(), CV_16SC1);
  cv::RNG(5).fill(noise, cv::RNG::NORMAL, 0, 4);
  cv::Mat noisy;
  cv::Mat img16;
  img.convertTo(img16, CV_16S);
  cv::Mat(img16 + noise).convertTo(noisy, CV_8U);

  std::vector<Feature2D> f = Grid(320, 240, 30, 20);
  cv::Mat d_img, d_same, d_noisy, d_other;
  std::vector<Feature2D> f1 = f, f2 = f, f3 = f, f4 = f;
  ASSERT_TRUE(ex->Compute(img, &f1, &d_img).ok());
  ASSERT_TRUE(ex->Compute(img, &f2, &d_same).ok());
  ASSERT_TRUE(ex->Compute(noisy, &f3, &d_noisy).ok());
  ASSERT_TRUE(ex->Compute(other, &f4, &d_other).ok());
  ASSERT_EQ(f1.size(), f.size());
  ASSERT_EQ(d_img.rows, static_cast<int>(f.size()));
  ASSERT_EQ(d_img.cols, kBriefBytes);
  ASSERT_EQ(d_img.type(), CV_8U);
  // Shifted: describe the shifted image at u + 1.
  std::vector<Feature2D> fs = f;
  for (Feature2D& x : fs) x.uv.x() += 1;
  cv::Mat d_shift;
  ASSERT_TRUE(ex->Compute(shifted, &fs, &d_shift).ok());
  double same = 0, shift = 0, noisy_d = 0, unrelated = 0, shift_wrong = 0;
  const int n = d_img.rows;
  for (int i = 0; i < n; ++i) {
    same += HammingDistance(d_img.ptr(i), d_same.ptr(i));
    shift += HammingDistance(d_img.ptr(i), d_shift.ptr(i));
    noisy_d += HammingDistance(d_img.ptr(i), d_noisy.ptr(i));
    unrelated += HammingDistance(d_img.ptr(i), d_other.ptr(i));
    shift_wrong += HammingDistance(d_img.ptr(i), d_img.ptr((i + 7) % n));
  }
  same /= n;
  shift /= n;
  noisy_d /= n;
  unrelated /= n;
  shift_wrong /= n;
  std::printf("mean Hamming: identical %.1f, shifted-aligned %.1f, noisy %.1f, unrelated %.1f, "
              "other feature %.1f\n", same, shift, noisy_d, unrelated, shift_wrong);
  EXPECT_EQ(same, 0.0);
  EXPECT_EQ(shift, 0.0) << "an integer shift of the image with the same shift of the centre";
  EXPECT_LT(noisy_d, 40.0);
  EXPECT_NEAR(unrelated, 128.0, 16.0);
  EXPECT_NEAR(shift_wrong, 128.0, 20.0);
}

TEST(Brief, SubpixelMisalignmentStaysSmall) {
  auto ex = BriefExtractor::Create();
  ASSERT_TRUE(ex.ok());
  const cv::Mat img = Texture(320, 240, 3);
  // Half-pixel translated image: centre rounding differs by <= 0.5 px.
  cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, 0.5, 0, 1, 0.5);
  cv::Mat moved;
  cv::warpAffine(img, moved, M, img.size(), cv::INTER_LINEAR);
  std::vector<Feature2D> f = Grid(320, 240, 30, 20), g = f;
  for (Feature2D& x : g) x.uv += Eigen::Vector2d(0.5, 0.5);
  cv::Mat a, b;
  ASSERT_TRUE(ex->Compute(img, &f, &a).ok());
  ASSERT_TRUE(ex->Compute(moved, &g, &b).ok());
  ASSERT_EQ(a.rows, b.rows);
  double mean = 0;
  for (int i = 0; i < a.rows; ++i) mean += HammingDistance(a.ptr(i), b.ptr(i));
  mean /= a.rows;
  EXPECT_LT(mean, 64.0);
}

TEST(Brief, DropsFeaturesWhosePatchDoesNotFit) {
  auto ex = BriefExtractor::Create();
  ASSERT_TRUE(ex.ok());
  const cv::Mat img = Texture(200, 100, 4);
  std::vector<Feature2D> f(4);
  f[0].uv = Eigen::Vector2d(100, 50);    // fits
  f[1].uv = Eigen::Vector2d(3, 50);      // too close to the left edge
  f[2].uv = Eigen::Vector2d(ex->border() - 1, ex->border() - 1);  // fits exactly
  f[3].uv = Eigen::Vector2d(199 - (ex->border() - 2), 50);         // one px short
  f[0].score = 1;
  f[2].score = 3;
  cv::Mat d;
  ASSERT_TRUE(ex->Compute(img, &f, &d).ok());
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].score, 1);
  EXPECT_EQ(f[1].score, 3);
  EXPECT_EQ(d.rows, 2);
  std::vector<Feature2D> none;
  EXPECT_TRUE(ex->Compute(img, &none, &d).ok());
  EXPECT_TRUE(d.empty());
  EXPECT_FALSE(ex->Compute(cv::Mat(), &none, &d).ok());
  EXPECT_FALSE(ex->Compute(cv::Mat(10, 10, CV_32F), &none, &d).ok());
}

TEST(Brief, BatchHammingEqualsPairwise) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> q(kBriefBytes), rows(kBriefBytes * 9);
  for (auto& x : q) x = static_cast<std::uint8_t>(rng());
  for (auto& x : rows) x = static_cast<std::uint8_t>(rng());
  std::memcpy(rows.data() + 4 * kBriefBytes, q.data(), kBriefBytes);  // one identical row
  std::vector<const std::uint8_t*> ptrs;
  for (int k = 8; k >= 0; --k) ptrs.push_back(rows.data() + k * kBriefBytes);  // any order
  std::vector<int> out(9, -1);
  HammingDistances(q.data(), ptrs.data(), 9, out.data());
  for (int k = 0; k < 9; ++k) EXPECT_EQ(out[k], HammingDistance(q.data(), ptrs[k])) << k;
  EXPECT_EQ(out[4], 0);
  HammingDistances(q.data(), ptrs.data(), 0, nullptr);  // empty list: nothing read or written
}

TEST(Brief, ComputeWithAScratchImageEqualsCompute) {
  auto ex = BriefExtractor::Create();
  ASSERT_TRUE(ex.ok());
  const cv::Mat a = Texture(320, 200, 11), b = Texture(200, 120, 12);
  cv::Mat scratch;
  for (const cv::Mat& img : {a, b, a}) {  // the scratch changes size and back
    std::vector<Feature2D> f1 = Grid(img.cols, img.rows, 10, 13), f2 = f1;
    cv::Mat d1, d2;
    ASSERT_TRUE(ex->Compute(img, &f1, &d1).ok());
    ASSERT_TRUE(ex->Compute(img, &f2, &d2, &scratch).ok());
    ASSERT_EQ(f1.size(), f2.size());
    ASSERT_FALSE(f1.empty());
    ASSERT_EQ(d1.size(), d2.size());
    EXPECT_EQ(cv::norm(d1, d2, cv::NORM_INF), 0.0);
    std::uint8_t one[kBriefBytes];
    ASSERT_TRUE(ex->DescribeSmoothed(scratch, f2[3].uv.x(), f2[3].uv.y(), one));
    EXPECT_EQ(std::memcmp(one, d2.ptr<std::uint8_t>(3), kBriefBytes), 0);
  }
  std::vector<Feature2D> f;
  cv::Mat d;
  EXPECT_FALSE(ex->Compute(a, &f, &d, nullptr).ok());
}

}  // namespace
}  // namespace vo
