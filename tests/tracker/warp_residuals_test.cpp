// vo-test-libs: vo_core vo_tracker_warp_residuals
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// src/tracker/warp_residuals.h: every build gives the portable build's bits
// and its decision (false when a sample leaves the image or a denominator is
// too small), on warps near the identity and far from it, patches inside the
// image, at its edges (the scalar byte reads) and leaving it; and the portable
// build is the per-pixel Bilinear form the tracker used.
#include "tracker/warp_residuals.h"

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tracker/bilinear.h"

namespace vo {
namespace internal {
namespace {

struct Patch {
  std::vector<double> x, y, templ;
};

Patch MakePatch(int side, std::mt19937_64* gen) {
  std::uniform_real_distribution<double> frac(-0.5, 0.5), grey(0.0, 255.0);
  Patch p;
  const double ox = frac(*gen), oy = frac(*gen);
  const int r = side / 2;
  for (int v = -r; v <= r; ++v) {
    for (int u = -r; u <= r; ++u) {
      p.x.push_back(u - ox);
      p.y.push_back(v - oy);
      p.templ.push_back(std::round(grey(*gen)));
    }
  }
  return p;
}

WarpTrial Trial(const cv::Mat& image, const Patch& p, double ux, double uy, const double* th) {
  WarpTrial t;
  t.image = &image;
  t.xs_x = p.x.data();
  t.xs_y = p.y.data();
  t.templ = p.templ.data();
  t.n = static_cast<int>(p.x.size());
  t.uref_x = ux;
  t.uref_y = uy;
  t.th = th;
  return t;
}

TEST(WarpResiduals, EveryBuildGivesThePortableBitsAndDecision) {
  cv::Mat image(120, 203, CV_8UC1);
  cv::RNG rng(20261224);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> at_x(-10.0, image.cols + 10.0),
      at_y(-10.0, image.rows + 10.0);
  const std::vector<std::string> kernels = WarpResidualKernels();
  ASSERT_FALSE(kernels.empty());
  EXPECT_EQ(kernels.back(), "portable");
  int accepted = 0, refused = 0, with_rows = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int side = trial % 3 == 0 ? 15 : (trial % 3 == 1 ? 7 : 5);  // 225, 49, 25 pixels
    const Patch p = MakePatch(side, &gen);
    const double far = trial % 10 == 0 ? 1.0 : 0.05;  // now and then a strong warp
    double th[10] = {1.0 + far * unit(gen), far * unit(gen), far * unit(gen),
                     1.0 + far * unit(gen), 3.0 * unit(gen), 3.0 * unit(gen),
                     0.02 * far * unit(gen), 0.02 * far * unit(gen), 1.0 + 0.1 * unit(gen),
                     5.0 * unit(gen)};
    // Centres anywhere from outside to inside, so patches cross every edge.
    const double ux = at_x(gen), uy = at_y(gen);
    std::vector<double> want(p.x.size(), -1.0);
    const bool ok = WarpResidualsWithKernel("portable", Trial(image, p, ux, uy, th), want.data());
    (ok ? accepted : refused) += 1;
    const std::size_t n = p.x.size();
    std::vector<double> want_r(n, -1.0), want_v(n, -1.0), want_rows(n * kWarpParams, -1.0);
    const bool ok_rows = WarpJacobianWithKernel("portable", Trial(image, p, ux, uy, th),
                                                want_r.data(), want_v.data(), want_rows.data());
    if (ok_rows) ++with_rows;
    if (ok_rows) {
      ASSERT_TRUE(ok) << trial;  // the gradient needs more of the image, never less
      ASSERT_EQ(std::memcmp(want_r.data(), want.data(), n * sizeof(double)), 0) << trial;
    }
    for (const std::string& k : kernels) {
      std::vector<double> got(n, -2.0);
      ASSERT_EQ(WarpResidualsWithKernel(k, Trial(image, p, ux, uy, th), got.data()), ok)
          << k << " trial " << trial;
      std::vector<double> r(n, -2.0), v(n, -2.0), rows(n * kWarpParams, -2.0);
      ASSERT_EQ(WarpJacobianWithKernel(k, Trial(image, p, ux, uy, th), r.data(), v.data(),
                                       rows.data()),
                ok_rows)
          << k << " trial " << trial;
      if (ok) {
        ASSERT_EQ(std::memcmp(got.data(), want.data(), n * sizeof(double)), 0)
            << k << " trial " << trial;
      }
      if (ok_rows) {
        ASSERT_EQ(std::memcmp(r.data(), want_r.data(), n * sizeof(double)), 0) << k << trial;
        ASSERT_EQ(std::memcmp(v.data(), want_v.data(), n * sizeof(double)), 0) << k << trial;
        ASSERT_EQ(std::memcmp(rows.data(), want_rows.data(), rows.size() * sizeof(double)), 0)
            << k << " trial " << trial;
      }
    }
  }
  // Both outcomes, many times each.
  EXPECT_GT(accepted, 500);
  EXPECT_GT(refused, 500);
  EXPECT_GT(with_rows, 500);
}

TEST(WarpResiduals, PortableIsBilinearOfTheWarpedPixel) {
  cv::Mat image(40, 50, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  std::mt19937_64 gen(11);
  const Patch p = MakePatch(5, &gen);
  const double th[10] = {1.01, 0.02, -0.01, 0.99, 0.3, -0.2, 0.001, -0.002, 1.05, 2.0};
  std::vector<double> res(p.x.size());
  ASSERT_TRUE(WarpResidualsWithKernel("portable", Trial(image, p, 20.5, 18.25, th), res.data()));
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const double den = 1.0 + (th[6] * p.x[i] + th[7] * p.y[i]);
    const double wx = ((th[0] * p.x[i] + th[1] * p.y[i]) + th[4]) / den;
    const double wy = ((th[2] * p.x[i] + th[3] * p.y[i]) + th[5]) / den;
    double v;
    ASSERT_TRUE(Bilinear(image, 20.5 + wx, 18.25 + wy, &v));
    EXPECT_EQ(res[i], th[8] * v + th[9] - p.templ[i]) << i;
  }
  // The Jacobian rows: SampleWithGradient's value and gradient in Evaluate's
  // expressions.
  std::vector<double> r(p.x.size()), v(p.x.size()), rows(p.x.size() * kWarpParams);
  ASSERT_TRUE(WarpJacobianWithKernel("portable", Trial(image, p, 20.5, 18.25, th), r.data(),
                                     v.data(), rows.data()));
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const double den = 1.0 + (th[6] * p.x[i] + th[7] * p.y[i]);
    const double wx = ((th[0] * p.x[i] + th[1] * p.y[i]) + th[4]) / den;
    const double wy = ((th[2] * p.x[i] + th[3] * p.y[i]) + th[5]) / den;
    double s, gx, gy;
    ASSERT_TRUE(SampleWithGradient(image, 20.5 + wx, 18.25 + wy, &s, &gx, &gy));
    EXPECT_EQ(r[i], res[i]);
    EXPECT_EQ(v[i], s);
    const double ax = th[8] * gx / den, ay = th[8] * gy / den, gw = ax * wx + ay * wy;
    const double want[kWarpParams] = {ax * p.x[i], ax * p.y[i], ay * p.x[i], ay * p.y[i], ax,
                                      ay, -gw * p.x[i], -gw * p.y[i], s, 1.0};
    for (int j = 0; j < kWarpParams; ++j) EXPECT_EQ(rows[i * kWarpParams + j], want[j]) << i;
  }
  // A denominator at 0.1 and a centre off the image: refused.
  const double flat[10] = {1.0, 0.0, 0.0, 1.0, 0.0, 0.0, -0.45, 0.0, 1.0, 0.0};
  EXPECT_FALSE(WarpResidualsWithKernel("portable", Trial(image, p, 20.0, 18.0, flat), res.data()));
  EXPECT_FALSE(WarpResidualsWithKernel("portable", Trial(image, p, -3.0, 18.0, th), res.data()));
  EXPECT_FALSE(WarpResidualsWithKernel("no-such-build", Trial(image, p, 20.5, 18.25, th),
                                       res.data()));
}

// An image of more than 2 GiB (only the pages near the patch touched): the
// vector builds' 32-bit gather offsets would wrap there; they give the
// portable build's bits.
TEST(WarpResiduals, ImagesBeyondTwoGigabytesGiveThePortableBits) {
  const int rows = 1100000, cols = 2000;  // 2.2e9 bytes
  cv::Mat image(rows, cols, CV_8UC1);
  const cv::Rect near(900, rows - 60, 200, 50);
  cv::RNG rng(5);
  cv::Mat region = image(near);
  rng.fill(region, cv::RNG::UNIFORM, 0, 256);
  std::mt19937_64 gen(13);
  const Patch p = MakePatch(15, &gen);
  const double th[10] = {1.01, 0.02, -0.01, 0.99, 0.3, -0.2, 0.001, -0.002, 1.05, 2.0};
  const double ux = 1000.25, uy = rows - 35.5;
  const std::size_t n = p.x.size();
  std::vector<double> want(n), want_v(n), want_rows(n * kWarpParams);
  ASSERT_TRUE(WarpResidualsWithKernel("portable", Trial(image, p, ux, uy, th), want.data()));
  ASSERT_TRUE(WarpJacobianWithKernel("portable", Trial(image, p, ux, uy, th), want.data(),
                                     want_v.data(), want_rows.data()));
  for (const std::string& k : WarpResidualKernels()) {
    std::vector<double> r(n), v(n), jr(n * kWarpParams);
    ASSERT_TRUE(WarpResidualsWithKernel(k, Trial(image, p, ux, uy, th), r.data())) << k;
    EXPECT_EQ(std::memcmp(r.data(), want.data(), n * sizeof(double)), 0) << k;
    ASSERT_TRUE(WarpJacobianWithKernel(k, Trial(image, p, ux, uy, th), r.data(), v.data(),
                                       jr.data()))
        << k;
    EXPECT_EQ(std::memcmp(jr.data(), want_rows.data(), jr.size() * sizeof(double)), 0) << k;
  }
}

}  // namespace
}  // namespace internal
}  // namespace vo
