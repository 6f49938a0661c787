// vo-test-libs: vo_core vo_correlation vo_detector_forstner vo_detector_box_sum vo_stereo_matcher_pyramid_correlation vo_geometry_triangulation
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/stereo_matcher/pyramid_correlation.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vo/detector/forstner.h"

namespace vo {
namespace {

std::unique_ptr<StereoMatcher> MakeMatcher(const PyramidCorrelationOptions& o) {
  auto m = MakePyramidCorrelationMatcher(o);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return std::move(m).value();
}

FeatureSet Detect(const cv::Mat& img, int n) {
  ForstnerOptions o;
  o.max_features = n;
  o.grid_rows = o.grid_cols = 15;
  o.border = 12;
  FeatureSet fs;
  auto det = MakeForstnerDetector(o);
  EXPECT_TRUE(det.ok());
  EXPECT_TRUE((*det)->Detect({img}, ImageSide::kLeft, {}, &fs).ok());
  return fs;
}

FrameState MakeFrame(const cv::Mat& l, const cv::Mat& r, int levels) {
  FrameState f;
  BuildPyramid(l, levels, &f.left_pyramid);
  BuildPyramid(r, levels, &f.right_pyramid);
  return f;
}

// Band-limited analytic texture (exact subpixel shifts).
struct Texture {
  std::vector<std::array<double, 3>> waves;
  explicit Texture(unsigned seed) {
    std::mt19937 gen(seed);
    std::uniform_real_distribution<double> ang(0, 2 * M_PI), wl(6.0, 40.0);
    for (int i = 0; i < 40; ++i) {
      const double a = ang(gen), k = 2 * M_PI / wl(gen);
      waves.push_back({k * std::cos(a), k * std::sin(a), ang(gen)});
    }
  }
  cv::Mat Render(int rows, int cols, double dx, double sigma, std::mt19937* gen) const {
    cv::Mat img(rows, cols, CV_8UC1);
    std::normal_distribution<double> noise(0, sigma > 0 ? sigma : 1);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        double v = 0;
        for (const auto& w : waves) v += std::sin(w[0] * (c + dx) + w[1] * r + w[2]);
        v = 128 + 35 * v / std::sqrt(20.0);
        if (sigma > 0) v += noise(*gen);
        img.at<std::uint8_t>(r, c) = cv::saturate_cast<std::uint8_t>(std::lround(v));
      }
    return img;
  }
};

StereoCamera Camera(int w, int h, double fx, double b) {
  StereoCamera c;
  c.fx = c.fy = fx;
  c.cx = w / 2.0;
  c.cy = h / 2.0;
  c.baseline = b;
  c.width = w;
  c.height = h;
  return c;
}

TEST(PyramidCorrelation, SyntheticPlaneDepthAndCovarianceCalibration) {
  const int W = 320, H = 240;
  const StereoCamera cam = Camera(W, H, 500.0, 0.12);
  PyramidCorrelationOptions o;
  o.min_range = 2.0;
  o.max_range = 100.0;
  // The floor is an allowance for model errors real images have (rectification,
  // blur); this scene has none, so the noise model alone is calibrated.
  o.pixel_sigma_floor = 0.0;
  auto matcher = MakeMatcher(o);
  EXPECT_EQ(matcher->name(), "pyramid_correlation");
  EXPECT_EQ(matcher->RequiredPyramidLevels(), 3);
  std::mt19937 gen(5);
  double nees = 0, znees = 0, zerr2 = 0, zpred = 0;
  int n = 0, offered = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const double Z = 3.0 + 1.7 * trial;  // fronto-parallel plane
    const double d = cam.fx * cam.baseline / Z;
    const Texture tex(11 + trial);
    // Right pixel (c, r) sees the texture at c + d: right(u) = left(u + d).
    const cv::Mat l = tex.Render(H, W, 0.0, 2.0, &gen);
    const cv::Mat r = tex.Render(H, W, d, 2.0, &gen);
    const FrameState frame = MakeFrame(l, r, 3);
    const FeatureSet fs = Detect(l, 100);
    std::vector<StereoFeature> out;
    ASSERT_TRUE(matcher->Match(frame, cam, fs, &out).ok());
    offered += static_cast<int>(fs.size());
    for (const StereoFeature& s : out) {
      ASSERT_GE(s.left_index, 0);
      EXPECT_EQ(s.left.uv, fs.features[static_cast<std::size_t>(s.left_index)].uv);
      const Eigen::Vector2d l_uv = s.left.uv;
      const Eigen::Vector3d truth(Z * (l_uv.x() - cam.cx) / cam.fx, Z * (l_uv.y() - cam.cy) / cam.fy, Z);
      const Eigen::Vector3d e = s.p_cam - truth;
      nees += e.dot(s.covariance.inverse() * e) / 3.0;
      // The truth is defined by the (error-free) left pixel, so only the
      // disparity is in error: the depth is the fair calibration measure.
      znees += e.z() * e.z() / s.covariance(2, 2);
      zerr2 += e.z() * e.z();
      zpred += s.covariance(2, 2);
      ++n;
      EXPECT_NEAR(s.right.uv.x(), l_uv.x() - d, 0.3);
      EXPECT_NEAR(s.right.uv.y(), l_uv.y(), 0.3);
    }
  }
  ASSERT_GT(n, 0);
  std::printf("synthetic plane: %d of %d accepted, depth NEES = %.3f, 3-D mean NEES/3 = %.3f, "
              "rms Z err %.4f m, predicted rms Z %.4f m\n",
              n, offered, znees / n, nees / n, std::sqrt(zerr2 / n), std::sqrt(zpred / n));
  EXPECT_GT(n, offered * 0.7);
  // Measured 1.045 (3-D 1.039) with nav_corimg's Lucas-Kanade covariance; the
  // parabola model of session 1 with the default floor gave 0.40.
  EXPECT_GT(znees / n, 0.75);
  EXPECT_LT(znees / n, 1.35);
}

TEST(PyramidCorrelation, MiddleburyAloeShareWithinOnePixel) {
  const char* env = std::getenv("VO_DATA_DIR");
  const std::string dir = std::string(env ? env : VO_SOURCE_DIR "/../shared/data") + "/middlebury-aloe";
  const cv::Mat l = cv::imread(dir + "/aloeL.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat r = cv::imread(dir + "/aloeR.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat gt = cv::imread(dir + "/aloeGT.png", cv::IMREAD_UNCHANGED);
  if (l.empty() || r.empty() || gt.empty()) GTEST_SKIP() << "needs " << dir;
  ASSERT_EQ(gt.type(), CV_8UC1);
  double gmin, gmax;
  cv::minMaxLoc(gt, &gmin, &gmax, nullptr, nullptr, gt > 0);
  // Arbitrary camera: fx b = 100 px m, so a disparity range [dmin, dmax]
  // is the range [100 / dmax, 100 / dmin] m.
  const StereoCamera cam = Camera(l.cols, l.rows, 1000.0, 0.1);
  PyramidCorrelationOptions o;
  o.levels = {3, 2, 1, 0};
  o.min_range = 100.0 / (gmax + 10.0);
  o.max_range = 100.0 / std::max(1.0, gmin - 10.0);
  o.min_score = {0.8};
  auto matcher = MakeMatcher(o);
  const FrameState frame = MakeFrame(l, r, 4);
  const FeatureSet fs = Detect(l, 200);
  std::vector<StereoFeature> out;
  ASSERT_TRUE(matcher->Match(frame, cam, fs, &out).ok());
  int with_gt = 0, good = 0;
  for (const StereoFeature& s : out) {
    const int u = static_cast<int>(std::lround(s.left.uv.x())), v = static_cast<int>(std::lround(s.left.uv.y()));
    const int g = gt.at<std::uint8_t>(v, u);
    if (g == 0) continue;
    ++with_gt;
    if (std::abs((s.left.uv.x() - s.right.uv.x()) - g) <= 1.0) ++good;
  }
  const double share = with_gt ? static_cast<double>(good) / with_gt : 0.0;
  std::printf("middlebury aloe: GT disparity %.0f..%.0f px; %zu features, %zu accepted (%.1f%%), "
              "%d with GT, %d within 1 px = %.1f%% of accepted-with-GT\n",
              gmin, gmax, fs.size(), out.size(), 100.0 * out.size() / fs.size(), with_gt, good,
              100.0 * share);
  EXPECT_GE(share, 0.9);
  EXPECT_GE(out.size(), fs.size() / 3);
}

TEST(PyramidCorrelation, BadInputIsAStatusOrEmpty) {
  const StereoCamera cam = Camera(200, 150, 400.0, 0.1);
  auto matcher = MakeMatcher({});
  std::mt19937 gen(1);
  const Texture tex(3);
  const cv::Mat l = tex.Render(150, 200, 0, 0, &gen), r = tex.Render(150, 200, 8.0, 0, &gen);
  FeatureSet fs;
  Feature2D f;
  std::vector<StereoFeature> out;
  // Wrong type, empty images, too few pyramid levels, null output.
  FrameState bad = MakeFrame(l, r, 3);
  bad.left_pyramid[0].convertTo(bad.left_pyramid[0], CV_32F);
  EXPECT_FALSE(matcher->Match(bad, cam, fs, &out).ok());
  FrameState empty;
  empty.left_pyramid = {cv::Mat()};
  empty.right_pyramid = {cv::Mat()};
  EXPECT_FALSE(matcher->Match(empty, cam, fs, &out).ok());
  EXPECT_FALSE(matcher->Match(MakeFrame(l, r, 2), cam, fs, &out).ok());
  const FrameState frame = MakeFrame(l, r, 3);
  EXPECT_FALSE(matcher->Match(frame, cam, fs, nullptr).ok());
  // Features outside the image, NaN, at the very edge (template does not fit),
  // and whose search window lies outside the right image (u < disparity range):
  // all simply absent.
  for (const Eigen::Vector2d& uv :
       {Eigen::Vector2d(-5, 20), Eigen::Vector2d(250, 20), Eigen::Vector2d(std::nan(""), 3),
        Eigen::Vector2d(1, 1), Eigen::Vector2d(199, 149), Eigen::Vector2d(3, 75),
        Eigen::Vector2d(100, 2), Eigen::Vector2d(1e300, -1e300)}) {
    f.uv = uv;
    fs.features.push_back(f);
  }
  ASSERT_TRUE(matcher->Match(frame, cam, fs, &out).ok());
  EXPECT_TRUE(out.empty());
  // Zero texture: nothing accepted.
  const cv::Mat flat(150, 200, CV_8UC1, cv::Scalar(100));
  fs.features.clear();
  for (int i = 0; i < 10; ++i) {
    f.uv = Eigen::Vector2d(60 + 10 * i, 70);
    fs.features.push_back(f);
  }
  ASSERT_TRUE(matcher->Match(MakeFrame(flat, flat, 3), cam, fs, &out).ok());
  EXPECT_TRUE(out.empty());
  // A valid feature is found (sanity for the cases above).
  ASSERT_TRUE(matcher->Match(frame, cam, fs, &out).ok());
  EXPECT_FALSE(out.empty());
  // Options.
  PyramidCorrelationOptions o;
  o.levels = {0, 1};
  EXPECT_FALSE(MakePyramidCorrelationMatcher(o).ok());
  o = PyramidCorrelationOptions();
  o.template_size = 10;
  EXPECT_FALSE(MakePyramidCorrelationMatcher(o).ok());
  o = PyramidCorrelationOptions();
  o.min_score = {0.5, 0.6};
  EXPECT_FALSE(MakePyramidCorrelationMatcher(o).ok());
  o = PyramidCorrelationOptions();
  o.max_range = 0.5;
  EXPECT_FALSE(MakePyramidCorrelationMatcher(o).ok());
}

}  // namespace
}  // namespace vo
