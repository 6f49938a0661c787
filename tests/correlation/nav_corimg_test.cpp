// vo-test-libs: vo_core vo_correlation
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/correlation/nav_corimg.h"

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace vo {
namespace {

// Plain reference: per window, remove both means and apply the slide's formula
// 2Σ(i1 i2) / (Σi1² + Σi2²) in double (Doc 6.5 p.14).
cv::Mat ReferenceSurface(const cv::Mat& t, const cv::Mat& s) {
  cv::Mat out(s.rows - t.rows + 1, s.cols - t.cols + 1, CV_64F);
  const double n = static_cast<double>(t.rows) * t.cols;
  double m1 = 0;
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) m1 += t.at<std::uint8_t>(r, c);
  m1 /= n;
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      double m2 = 0;
      for (int r = 0; r < t.rows; ++r)
        for (int c = 0; c < t.cols; ++c) m2 += s.at<std::uint8_t>(y + r, x + c);
      m2 /= n;
      double s12 = 0, s11 = 0, s22 = 0;
      for (int r = 0; r < t.rows; ++r) {
        for (int c = 0; c < t.cols; ++c) {
          const double i1 = t.at<std::uint8_t>(r, c) - m1;
          const double i2 = s.at<std::uint8_t>(y + r, x + c) - m2;
          s12 += i1 * i2;
          s11 += i1 * i1;
          s22 += i2 * i2;
        }
      }
      out.at<double>(y, x) = (s11 + s22) > 1e-9 ? 2.0 * s12 / (s11 + s22) : 0.0;
    }
  }
  return out;
}

cv::Mat RandomImage(int rows, int cols, std::uint64_t seed) {
  cv::Mat img(rows, cols, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  return img;
}

// A band-limited texture evaluated analytically, so a subpixel shift is exact
// (no interpolation error): a sum of sinusoids with wavelengths >= 5 px.
struct Texture {
  struct Wave {
    double kx, ky, phase, amp;
  };
  std::vector<Wave> waves;
  explicit Texture(std::uint64_t seed, double min_wavelength = 8.0) {
    std::mt19937_64 gen(seed);
    std::uniform_real_distribution<double> ang(0, 2 * M_PI), wl(min_wavelength, 32.0);
    for (int i = 0; i < 24; ++i) {
      const double a = ang(gen), k = 2 * M_PI / wl(gen);
      waves.push_back({k * std::cos(a), k * std::sin(a), ang(gen), 1.0});
    }
  }
  double operator()(double x, double y) const {
    double v = 0;
    for (const Wave& w : waves) v += w.amp * std::sin(w.kx * x + w.ky * y + w.phase);
    return 128.0 + 90.0 * v / std::sqrt(static_cast<double>(waves.size()) * 0.5) / 2.5;
  }
  // Image whose pixel (c, r) samples the texture at (c + dx, r + dy), plus noise.
  cv::Mat Render(int rows, int cols, double dx, double dy, double noise_sigma = 0.0,
                 std::mt19937_64* gen = nullptr) const {
    cv::Mat img(rows, cols, CV_8UC1);
    std::normal_distribution<double> noise(0.0, noise_sigma > 0 ? noise_sigma : 1.0);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        double v = (*this)(c + dx, r + dy);
        if (noise_sigma > 0) v += noise(*gen);
        img.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(std::lround(v));
      }
    }
    return img;
  }
};

TEST(NavCorimg, FastSurfaceEqualsSlowReference) {
  std::printf("nav_corimg kernel: %s\n", NavCorimgKernelName());
  const int shapes[][4] = {{3, 3, 5, 5},    {7, 7, 22, 22},  {11, 11, 74, 74},
                           {5, 9, 30, 41},  {9, 5, 19, 77},  {21, 21, 148, 40},
                           {15, 15, 15, 15}, {11, 11, 26, 131}, {1, 1, 4, 9}};
  std::uint64_t seed = 1;
  for (const auto& sh : shapes) {
    const cv::Mat big = RandomImage(sh[2] + 6, sh[3] + 9, seed++);
    // ROI views with odd offsets exercise non-contiguous rows.
    const cv::Mat search = big(cv::Rect(5, 3, sh[3], sh[2]));
    const cv::Mat templ = RandomImage(sh[0], sh[1], seed++);
    // Also a template correlated with itself (scores near 1).
    cv::Mat surface;
    ASSERT_TRUE(NavCorimgSurface(templ, search, &surface).ok());
    const cv::Mat ref = ReferenceSurface(templ, search);
    ASSERT_EQ(surface.size(), ref.size());
    double max_err = cv::norm(surface, ref, cv::NORM_INF);
    EXPECT_LT(max_err, 1e-12) << sh[0] << "x" << sh[1] << " in " << sh[2] << "x" << sh[3];
    const cv::Mat self_t = search(cv::Rect(0, 0, sh[1], sh[0]));
    ASSERT_TRUE(NavCorimgSurface(self_t, search, &surface).ok());
    max_err = cv::norm(surface, ReferenceSurface(self_t, search), cv::NORM_INF);
    EXPECT_LT(max_err, 1e-12);
    if (sh[0] * sh[1] > 1) {
      EXPECT_DOUBLE_EQ(surface.at<double>(0, 0), 1.0);
    }
  }
}

// Every kernel the CPU supports, forced one by one (the run-time choice only
// ever runs the widest), gives the run-time kernel's surface bit for bit,
// including widths that leave a partial vector and 0/255 extremes.
TEST(NavCorimg, EveryKernelGivesTheSameSurface) {
  const std::vector<std::string> kernels = NavCorimgSupportedKernels();
  ASSERT_FALSE(kernels.empty());
  EXPECT_EQ(kernels.front(), NavCorimgKernelName());
  EXPECT_EQ(kernels.back(), "scalar");
#if defined(__x86_64__)
  EXPECT_NE(std::find(kernels.begin(), kernels.end(), "sse2"), kernels.end());
#endif
  std::string list;
  for (const std::string& k : kernels) list += " " + k;
  std::printf("nav_corimg kernels supported here:%s\n", list.c_str());
  const int shapes[][4] = {{3, 3, 5, 5},   {11, 11, 74, 74}, {5, 9, 30, 41},   {9, 5, 19, 77},
                           {21, 21, 148, 40}, {11, 11, 26, 131}, {1, 1, 4, 9}, {13, 7, 40, 60}};
  std::uint64_t seed = 77;
  for (const auto& sh : shapes) {
    for (int extreme = 0; extreme < 2; ++extreme) {
      cv::Mat big = RandomImage(sh[2] + 4, sh[3] + 7, seed++);
      if (extreme) big = (big > 127);  // only 0 and 255
      const cv::Mat search = big(cv::Rect(3, 1, sh[3], sh[2]));
      const cv::Mat templ = search(cv::Rect(sh[3] - sh[1], sh[2] - sh[0], sh[1], sh[0])).clone();
      cv::Mat expected;
      ASSERT_TRUE(NavCorimgSurface(templ, search, &expected).ok());
      for (const std::string& k : kernels) {
        cv::Mat got;
        ASSERT_TRUE(NavCorimgSurfaceWithKernel(k, templ, search, &got).ok()) << k;
        ASSERT_EQ(got.size(), expected.size());
        EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0.0)
            << k << ": " << sh[0] << "x" << sh[1] << " in " << sh[2] << "x" << sh[3];
      }
    }
  }
  cv::Mat surface;
  const cv::Mat img = RandomImage(20, 20, 3);
  const Status bad = NavCorimgSurfaceWithKernel("avx9000", img(cv::Rect(0, 0, 5, 5)), img, &surface);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("supported: "), std::string::npos) << bad.message();
}

TEST(NavCorimg, SaturatedExtremesAreExact) {
  // Worst case for the integer sums: 0/255 checkerboards, 21x21 template.
  cv::Mat search(60, 70, CV_8UC1);
  for (int r = 0; r < search.rows; ++r)
    for (int c = 0; c < search.cols; ++c)
      search.at<std::uint8_t>(r, c) = ((r / 3 + c / 2) % 2) ? 255 : 0;
  const cv::Mat templ = search(cv::Rect(10, 12, 21, 21)).clone();
  cv::Mat surface;
  ASSERT_TRUE(NavCorimgSurface(templ, search, &surface).ok());
  EXPECT_LT(cv::norm(surface, ReferenceSurface(templ, search), cv::NORM_INF), 1e-12);
}

TEST(NavCorimg, RecoversSubpixelShiftNoiseFree) {
  const Texture tex(7);
  const int t = 11, s = 31;
  const cv::Mat search = tex.Render(s, s, 0.0, 0.0);
  double worst = 0;
  for (double dy = -0.5; dy <= 0.5001; dy += 0.125) {
    for (double dx = -0.5; dx <= 0.5001; dx += 0.125) {
      // Template pixel (c, r) = texture at (c + x0 + dx, r + y0 + dy): its centre
      // sits at search coordinates (x0 + 5 + dx, y0 + 5 + dy).
      const int x0 = 9, y0 = 11;
      const cv::Mat full = tex.Render(s, s, dx, dy);
      const cv::Mat templ = full(cv::Rect(x0, y0, t, t));
      CorrelationResult res;
      ASSERT_TRUE(NavCorimg(templ, search, &res).ok());
      ASSERT_TRUE(res.ok) << res.reason;
      const Eigen::Vector2d truth(x0 + t / 2 + dx, y0 + t / 2 + dy);
      const double err = (res.offset - truth).norm();
      worst = std::max(worst, err);
      EXPECT_LT(err, 0.05) << "shift " << dx << ", " << dy << " err " << (res.offset - truth).transpose();
      EXPECT_GT(res.score, 0.97);
      EXPECT_GT(res.score, 0.99);  // interpolated: near 1 for an exact shift
      EXPECT_TRUE((res.covariance * res.information - Eigen::Matrix2d::Identity()).norm() < 1e-9);
    }
  }
  std::printf("subpixel shift, noise-free, 11x11: worst error %.4f px\n", worst);
}

TEST(NavCorimg, FlatRidgeAndBorderAreRejected) {
  CorrelationResult res;
  const cv::Mat flat(31, 31, CV_8UC1, cv::Scalar(90));
  ASSERT_TRUE(NavCorimg(flat(cv::Rect(5, 5, 11, 11)), flat, &res).ok());
  EXPECT_FALSE(res.ok);
  EXPECT_NE(res.reason.find("plateau"), std::string::npos) << res.reason;

  // Vertical stripes: every row of positions scores the same (a ridge in y).
  cv::Mat stripes(31, 31, CV_8UC1);
  for (int r = 0; r < 31; ++r)
    for (int c = 0; c < 31; ++c)
      stripes.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(128 + 100 * std::sin(c * 0.7));
  ASSERT_TRUE(NavCorimg(stripes(cv::Rect(10, 10, 11, 11)), stripes, &res).ok());
  EXPECT_FALSE(res.ok);
  EXPECT_NE(res.reason.find("ridge"), std::string::npos) << res.reason;

  const Texture tex(3);
  const cv::Mat img = tex.Render(31, 31, 0, 0);
  ASSERT_TRUE(NavCorimg(img(cv::Rect(0, 8, 11, 11)), img, &res).ok());
  EXPECT_FALSE(res.ok);
  EXPECT_NE(res.reason.find("border"), std::string::npos) << res.reason;
  // Even where it fails, the integer peak is reported.
  EXPECT_EQ(res.best_integer, Eigen::Vector2i(0, 8));
}

TEST(NavCorimg, BadInputIsAStatus) {
  CorrelationResult res;
  const cv::Mat img = RandomImage(30, 30, 4);
  const cv::Mat t = img(cv::Rect(0, 0, 11, 11));
  EXPECT_FALSE(NavCorimg(cv::Mat(), img, &res).ok());
  EXPECT_FALSE(NavCorimg(t, cv::Mat(), &res).ok());
  EXPECT_FALSE(NavCorimg(img(cv::Rect(0, 0, 10, 11)), img, &res).ok());  // even
  cv::Mat f32;
  img.convertTo(f32, CV_32F);
  EXPECT_FALSE(NavCorimg(t, f32, &res).ok());
  cv::Mat color;
  cv::cvtColor(img, color, cv::COLOR_GRAY2BGR);
  EXPECT_FALSE(NavCorimg(t, color, &res).ok());
  EXPECT_FALSE(NavCorimg(t, img(cv::Rect(0, 0, 12, 30)), &res).ok());  // too small
  EXPECT_FALSE(NavCorimg(t, img, nullptr).ok());
  NavCorimgOptions bad;
  bad.covariance_scale = -1;
  EXPECT_FALSE(NavCorimg(t, img, &res, nullptr, bad).ok());
  cv::Mat surface;
  EXPECT_FALSE(NavCorimgSurface(t, img(cv::Rect(0, 0, 10, 30)), &surface).ok());
  EXPECT_TRUE(NavCorimgSurface(t, img(cv::Rect(0, 0, 11, 11)), &surface).ok());
  EXPECT_EQ(surface.size(), cv::Size(1, 1));
}

// Calibration of the covariance model: with noise on both images the
// normalised error e^T Sigma^-1 e / 2 should average ~1 (median 0.693 for a
// chi-square with 2 DoF, halved). Measured (mean / median NEES/2, rms error):
//   refine 10 (Lucas-Kanade, default): 2 DN 1.13 / 0.71, 0.040 px;
//     5 DN 1.13 / 0.67, 0.142 px; 10 DN 1.42 / 0.72, 0.314 px.
//   refine 0 (parabola): 2 DN 2.29 / 1.04, 0.073 px (its ~0.07 px bias, not
//     noise, dominates); 5 DN 0.76 / 0.51, 0.113 px; 10 DN 0.89 / 0.52, 0.260 px.
// The LK estimate is 1.8x more precise at 2 DN (camera-like noise) and 1.2-1.25x
// less precise at 5-10 DN, where its noisy image gradients cost more than the
// parabola's bias.
TEST(NavCorimg, CovarianceIsCalibratedOnNoisyPatches) {
  std::mt19937_64 gen(99);
  std::uniform_real_distribution<double> frac(-0.5, 0.5);
  for (int refine : {0, 10}) {
    for (double sigma : {2.0, 5.0, 10.0}) {
      NavCorimgOptions opt;
      opt.refine_iterations = refine;
      std::vector<double> neesv;
      double err2 = 0, pred = 0;
      int rejected = 0;
      for (int trial = 0; trial < 300; ++trial) {
        const Texture tex(1000 + trial);
        const double dx = frac(gen), dy = frac(gen);
        const cv::Mat search = tex.Render(31, 31, 0, 0, sigma, &gen);
        const cv::Mat templ = tex.Render(31, 31, dx, dy, sigma, &gen)(cv::Rect(10, 10, 11, 11));
        CorrelationResult res;
        ASSERT_TRUE(NavCorimg(templ, search, &res, nullptr, opt).ok());
        if (!res.ok) {
          ++rejected;
          continue;
        }
        const Eigen::Vector2d e = res.offset - Eigen::Vector2d(15 + dx, 15 + dy);
        neesv.push_back(e.dot(res.information * e) / 2.0);
        err2 += e.squaredNorm() / 2.0;
        pred += res.covariance.trace() / 2.0;
      }
      const int count = static_cast<int>(neesv.size());
      ASSERT_GT(count, 250);
      double nees = 0;
      for (double v : neesv) nees += v;
      nees /= count;
      std::sort(neesv.begin(), neesv.end());
      const double median = neesv[neesv.size() / 2];
      std::printf(
          "covariance calibration refine %d, sigma=%.0f DN: mean NEES/2 = %.3f, median %.3f "
          "(chi2_2 median/2 = 0.693), rms err %.4f px, predicted rms %.4f px, %d accepted, "
          "%d rejected\n",
          refine, sigma, nees, median, std::sqrt(err2 / count), std::sqrt(pred / count), count,
          rejected);
      if (refine > 0) {  // the default model is calibrated at every noise level
        EXPECT_GT(nees, 0.8);
        EXPECT_LT(nees, 1.6);
        EXPECT_GT(median, 0.55);
        EXPECT_LT(median, 0.9);
      } else if (sigma >= 5.0) {  // the parabola is, once its bias is below the noise
        EXPECT_GT(nees, 0.5);
        EXPECT_LT(nees, 1.5);
      }
    }
  }
}

}  // namespace
}  // namespace vo
