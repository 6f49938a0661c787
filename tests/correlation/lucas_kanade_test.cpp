// vo-test-libs: vo_core vo_correlation
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// RefineMatchLucasKanade (src/correlation/lucas_kanade.h): a match on the
// pixel grid re-measured to sub-pixel by Lucas-Kanade, as brief_temporal's
// `refine: lk` and brief_stereo's `subpixel: lk` use it.
#include "correlation/lucas_kanade.h"
#include "correlation/patch_refine.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace vo {
namespace internal {
namespace {

// A band-limited texture evaluated exactly: the sum of 16 random plane waves
// of 6-30 px wavelength, moved by (dx, dy) (content at x is at x + d), then
// rounded to 8 bit. Exact shifts, so no resampling kernel enters the truth.
cv::Mat Waves(int w, int h, unsigned seed, double dx = 0.0, double dy = 0.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct Wave { double kx, ky, phase, amp; };
  std::vector<Wave> waves;
  for (int i = 0; i < 16; ++i) {
    const double lambda = 6.0 + 24.0 * u(rng), angle = 2.0 * M_PI * u(rng);
    waves.push_back({2.0 * M_PI / lambda * std::cos(angle), 2.0 * M_PI / lambda * std::sin(angle),
                     2.0 * M_PI * u(rng), 6.0 + 8.0 * u(rng)});
  }
  cv::Mat img(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      double v = 128.0;
      for (const Wave& q : waves) v += q.amp * std::sin(q.kx * (x - dx) + q.ky * (y - dy) + q.phase);
      img.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(v);
    }
  }
  return img;
}

TEST(RefineMatchLucasKanade, RecoversSubPixelShiftsFromTheGridMatch) {
  const cv::Mat a = Waves(200, 160, 3);
  double worst = 0.0, worst_parabola = 0.0, sum = 0.0, sum_parabola = 0.0;
  for (const auto& d : {Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d(-0.45, 0.4),
                        Eigen::Vector2d(1.7, 0.25), Eigen::Vector2d(-2.2, -1.6)}) {
    const cv::Mat b = Waves(200, 160, 3, d.x(), d.y());
    for (const auto& uv : {Eigen::Vector2d(60, 50), Eigen::Vector2d(120, 90),
                           Eigen::Vector2d(90.0, 70.0)}) {
      // The descriptor match: the true position rounded to the grid.
      const Eigen::Vector2d truth = uv + d;
      const Eigen::Vector2d guess(std::round(truth.x()), std::round(truth.y()));
      Eigen::Vector2d r;
      ASSERT_TRUE(RefineMatchLucasKanade(a, uv, b, guess, 15, 3.0, 10, &r));
      worst = std::max(worst, (r - truth).cwiseAbs().maxCoeff());
      sum += (r - truth).norm();
      // The SSD search + parabola of refine "patch", for comparison.
      Eigen::Vector2d q;
      ASSERT_TRUE(RefineByPatchSsd(a, uv, b, guess, 15, 3, 3, &q));
      worst_parabola = std::max(worst_parabola, (q - truth).cwiseAbs().maxCoeff());
      sum_parabola += (q - truth).norm();
    }
  }
  // Measured: worst 0.0102 px, mean 0.0054; the parabola worst 0.26, mean 0.15.
  std::printf("12 matches: Lucas-Kanade worst %.4f px, mean %.4f; parabola worst %.4f, mean %.4f\n",
              worst, sum / 12, worst_parabola, sum_parabola / 12);
  EXPECT_LT(worst, 0.03);
  EXPECT_LT(sum, 0.2 * sum_parabola);
}

TEST(RefineMatchLucasKanade, ANonIntegerReferenceKeepsItsOffset) {
  // ref_uv between pixels (a level-1 corner in level-0 pixels): the template
  // is centred on the rounded position, the answer is still ref_uv's point.
  const cv::Mat a = Waves(200, 160, 5);
  const Eigen::Vector2d d(0.35, -0.6);
  const cv::Mat b = Waves(200, 160, 5, d.x(), d.y());
  const Eigen::Vector2d uv(80.5, 61.5);
  Eigen::Vector2d r;
  ASSERT_TRUE(RefineMatchLucasKanade(a, uv, b, Eigen::Vector2d(81, 61), 15, 3.0, 10, &r));
  EXPECT_NEAR(r.x(), uv.x() + d.x(), 0.03);
  EXPECT_NEAR(r.y(), uv.y() + d.y(), 0.03);
}

TEST(RefineMatchLucasKanade, RefusesWhatItCannotMeasure) {
  const cv::Mat a = Waves(120, 100, 7);
  const cv::Mat b = Waves(120, 100, 7, 2.6, 0.0);
  Eigen::Vector2d r(-1, -1);
  // The true point is 2.6 px from the guess: beyond max_shift 2.
  EXPECT_FALSE(RefineMatchLucasKanade(a, Eigen::Vector2d(60, 50), b, Eigen::Vector2d(60, 50), 15,
                                      2.0, 10, &r));
  EXPECT_EQ(r, Eigen::Vector2d(-1, -1)) << "untouched on failure";
  // The template would leave the reference image.
  EXPECT_FALSE(RefineMatchLucasKanade(a, Eigen::Vector2d(3, 50), b, Eigen::Vector2d(5, 50), 15,
                                      3.0, 10, &r));
  // The search support would leave the image.
  EXPECT_FALSE(RefineMatchLucasKanade(a, Eigen::Vector2d(60, 50), b, Eigen::Vector2d(116, 50),
                                      15, 3.0, 10, &r));
  // Non-finite and even windows.
  EXPECT_FALSE(RefineMatchLucasKanade(a, Eigen::Vector2d(NAN, 50), b, Eigen::Vector2d(60, 50),
                                      15, 3.0, 10, &r));
  EXPECT_FALSE(RefineMatchLucasKanade(a, Eigen::Vector2d(60, 50), b, Eigen::Vector2d(60, 50), 14,
                                      3.0, 10, &r));
  // A flat patch: singular system.
  const cv::Mat flat(100, 100, CV_8UC1, cv::Scalar(128));
  EXPECT_FALSE(RefineMatchLucasKanade(flat, Eigen::Vector2d(50, 50), flat,
                                      Eigen::Vector2d(50, 50), 15, 3.0, 10, &r));
}

}  // namespace
}  // namespace internal
}  // namespace vo
