// vo-test-libs: vo_core vo_detector_fast_grid vo_detector_fast9 vo_detector_blur_measure vo_detector_brief vo_detector_gaussian_u8
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/detector/fast_grid.h"

#include <cstdlib>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/data_dir.h"

namespace vo {
namespace {

// A "scene" of random grey rectangles and discs over a smooth gradient.
cv::Mat Scene(int w, int h, unsigned seed) {
  cv::Mat img(h, w, CV_8UC1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) img.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(60 + 80 * u / w);
  }
  std::mt19937 rng(seed);
  auto uni = [&](int lo, int hi) { return lo + static_cast<int>(rng() % (hi - lo + 1)); };
  for (int i = 0; i < 900; ++i) {
    const cv::Point p(uni(0, w - 1), uni(0, h - 1));
    const cv::Scalar g(uni(0, 255));
    if (i % 2) {
      cv::rectangle(img, cv::Rect(p.x, p.y, uni(4, 30), uni(4, 30)), g, cv::FILLED);
    } else {
      cv::circle(img, p, uni(2, 12), g, cv::FILLED, cv::LINE_AA);
    }
  }
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.8);
  return img;
}

std::unique_ptr<FastGridDetector> Make(const FastGridOptions& o = {}) {
  auto d = MakeFastGridDetector(o);
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  return std::move(d).value();
}

TEST(FastGrid, SpreadsFeaturesSortedWithDescriptors) {
  FastGridOptions o;
  auto det = Make(o);
  EXPECT_EQ(det->name(), "fast_grid");
  EXPECT_TRUE(det->ProducesDescriptors());
  const cv::Mat img = Scene(640, 480, 1);
  FeatureSet fs;
  ASSERT_TRUE(det->Detect({img}, ImageSide::kLeft, {}, &fs).ok());
  ASSERT_GT(fs.size(), 0u);
  ASSERT_EQ(fs.descriptors.rows, static_cast<int>(fs.size()));
  EXPECT_EQ(fs.descriptors.cols, kBriefBytes);
  std::vector<int> per_cell(o.grid_rows * o.grid_cols, 0);
  const int B = 24;  // BRIEF 48 patch -> border 24
  for (std::size_t i = 0; i < fs.size(); ++i) {
    const Eigen::Vector2d uv = fs.features[i].uv;
    EXPECT_GE(uv.x(), B);
    EXPECT_GE(uv.y(), B);
    EXPECT_LT(uv.x(), img.cols - B);
    EXPECT_LT(uv.y(), img.rows - B);
    if (i > 0) {
      EXPECT_GE(fs.features[i - 1].score, fs.features[i].score);
    }
    const int c = std::min(o.grid_cols - 1, static_cast<int>((uv.x() - B) * o.grid_cols / (img.cols - 2 * B)));
    const int r = std::min(o.grid_rows - 1, static_cast<int>((uv.y() - B) * o.grid_rows / (img.rows - 2 * B)));
    ++per_cell[r * o.grid_cols + c];
  }
  for (std::size_t k = 0; k < per_cell.size(); ++k) EXPECT_GT(per_cell[k], 0) << "cell " << k;
  for (int n : per_cell) EXPECT_LE(n, o.max_per_cell);
  std::printf("features on a 640x480 scene: %zu\n", fs.size());
}

TEST(FastGrid, AdaptsThresholdsToContrastChange) {
  FastGridOptions o;
  auto det = Make(o);
  const FastGridDetector* state = det.get();
  ASSERT_NE(state, nullptr);
  const cv::Mat bright = Scene(640, 480, 2);
  FeatureSet fs;
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(det->Detect({bright}, ImageSide::kLeft, {}, &fs).ok());
  const double before = static_cast<double>(fs.size());
  const double thr_before = state->threshold(ImageSide::kLeft, 1, 3);
  // Lighting drop: contrast x0.35 and a brightness offset.
  cv::Mat dim;
  bright.convertTo(dim, CV_8U, 0.35, 30);
  ASSERT_TRUE(det->Detect({dim}, ImageSide::kLeft, {}, &fs).ok());
  const double first = static_cast<double>(fs.size());
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(det->Detect({dim}, ImageSide::kLeft, {}, &fs).ok());
  const double after = static_cast<double>(fs.size());
  std::printf("features: adapted %.0f, first dim frame %.0f, after 8 more dim frames %.0f\n",
              before, first, after);
  EXPECT_LT(first, 0.7 * before) << "the change must actually hurt a fixed threshold";
  EXPECT_NEAR(after, before, 0.3 * before);
  EXPECT_LT(state->threshold(ImageSide::kLeft, 1, 3), thr_before);
  // The right side has its own, untouched state.
  EXPECT_EQ(state->threshold(ImageSide::kRight, 1, 3), o.initial_threshold);
  EXPECT_TRUE(state->last_cell_counts(ImageSide::kRight).empty());
  det->Reset();
  EXPECT_EQ(state->threshold(ImageSide::kLeft, 1, 3), o.initial_threshold);
}

// settle_first_frame: a low-contrast first frame (the lighting of the test
// above) gets most of its corners on frame 0 instead of after several frames;
// only starved cells are settled, only on the first frame, and again after
// Reset; off (the thesis) changes nothing.
TEST(FastGrid, SettleFirstFrameAcquiresALowContrastStart) {
  // Low contrast and a 3 px blur (issue 12's town_nuisance start).
  cv::Mat dim;
  Scene(640, 480, 2).convertTo(dim, CV_8U, 0.35, 30);
  cv::GaussianBlur(dim, dim, cv::Size(0, 0), 3.0);
  FastGridOptions o;
  auto plain = Make(o);
  o.settle_first_frame = true;
  auto settled = Make(o);
  FeatureSet fp, fs;
  ASSERT_TRUE(plain->Detect({dim}, ImageSide::kLeft, {}, &fp).ok());
  ASSERT_TRUE(settled->Detect({dim}, ImageSide::kLeft, {}, &fs).ok());
  // Steady state of the plain detector on the same image, for reference.
  FeatureSet steady;
  for (int i = 0; i < 12; ++i) ASSERT_TRUE(plain->Detect({dim}, ImageSide::kLeft, {}, &steady).ok());
  std::printf("frame 0: plain %zu, settled %zu; plain after 12 frames %zu\n", fp.size(), fs.size(),
              steady.size());
  EXPECT_LT(fp.size(), 0.6 * steady.size()) << "the start must actually be starved";
  EXPECT_GT(fs.size(), 0.8 * steady.size());
  const std::vector<int>& counts = settled->last_cell_counts(ImageSide::kLeft);
  const double low = o.target_per_cell * (1.0 - o.adapt_tolerance);
  for (int r = 0; r < o.grid_rows; ++r) {
    for (int c = 0; c < o.grid_cols; ++c) {
      const int n = counts[static_cast<std::size_t>(r * o.grid_cols + c)];
      // Every cell either reached the band's floor or went to min_threshold
      // (whose last step is recorded after the detection: one factor below).
      if (n < low) {
        EXPECT_LE(settled->threshold(ImageSide::kLeft, r, c), o.min_threshold * o.adapt_factor);
      }
    }
  }
  // Second frame: one adaptation step per cell at most, no re-detection.
  const double t0 = settled->threshold(ImageSide::kLeft, 1, 3);
  ASSERT_TRUE(settled->Detect({dim}, ImageSide::kLeft, {}, &fs).ok());
  const double t1 = settled->threshold(ImageSide::kLeft, 1, 3);
  EXPECT_GE(t1, t0 / o.adapt_factor - 1e-9);
  EXPECT_LE(t1, t0 * o.adapt_factor + 1e-9);
  // After Reset it settles again.
  settled->Reset();
  FeatureSet again;
  ASSERT_TRUE(settled->Detect({dim}, ImageSide::kLeft, {}, &again).ok());
  EXPECT_GT(again.size(), 0.8 * steady.size());
  // A well-lit first frame: no starved cell, the same output as the thesis.
  const cv::Mat bright = Scene(640, 480, 2);
  auto p2 = Make(FastGridOptions{});
  auto s2 = Make(o);
  FeatureSet a, b;
  ASSERT_TRUE(p2->Detect({bright}, ImageSide::kLeft, {}, &a).ok());
  ASSERT_TRUE(s2->Detect({bright}, ImageSide::kLeft, {}, &b).ok());
  bool starved = false;
  for (int n : p2->last_cell_counts(ImageSide::kLeft)) starved = starved || n < low;
  ASSERT_FALSE(starved) << "the well-lit scene must fill every cell at initial_threshold";
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a.features[i].uv, b.features[i].uv);
}

TEST(FastGrid, HonoursRetained) {
  FastGridOptions o;
  o.min_distance = 8.0;
  auto det = Make(o);
  const cv::Mat img = Scene(640, 480, 3);
  FeatureSet all;
  ASSERT_TRUE(det->Detect({img}, ImageSide::kLeft, {}, &all).ok());
  std::vector<Feature2D> retained(all.features.begin(), all.features.begin() + all.size() / 2);
  det->Reset();
  FeatureSet fresh;
  ASSERT_TRUE(det->Detect({img}, ImageSide::kLeft, retained, &fresh).ok());
  ASSERT_GT(fresh.size(), 0u);
  EXPECT_LT(fresh.size(), all.size());
  for (const Feature2D& f : fresh.features) {
    for (const Feature2D& r : retained) {
      ASSERT_GE((f.uv - r.uv).norm(), o.min_distance);
    }
  }
}

TEST(FastGrid, NoDescriptorModeCapsAndRejectsBadInput) {
  FastGridOptions o;
  o.descriptor = "none";
  o.max_features = 100;
  auto det = Make(o);
  EXPECT_FALSE(det->ProducesDescriptors());
  FeatureSet fs;
  ASSERT_TRUE(det->Detect({Scene(640, 480, 4)}, ImageSide::kRight, {}, &fs).ok());
  EXPECT_EQ(fs.size(), 100u);
  EXPECT_TRUE(fs.descriptors.empty());
  EXPECT_FALSE(det->Detect({cv::Mat(10, 10, CV_32F)}, ImageSide::kLeft, {}, &fs).ok());
  ASSERT_TRUE(det->Detect({cv::Mat(20, 20, CV_8U, cv::Scalar(0))}, ImageSide::kLeft, {}, &fs).ok());
  EXPECT_EQ(fs.size(), 0u) << "tiny and flat: OK and empty";
  FastGridOptions bad;
  bad.descriptor = "orb";
  EXPECT_FALSE(MakeFastGridDetector(bad).ok());
  bad = FastGridOptions();
  bad.max_per_cell = bad.target_per_cell - 1;
  EXPECT_FALSE(MakeFastGridDetector(bad).ok());
}

std::string DataDir() { return testing::SharedDataDir(); }

TEST(FastGrid, KittiFrameCountAndSpread) {
  const std::string path = DataDir() + "/kitti-06-000-050/image_0/000000.png";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "needs " << path;
  const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  FastGridOptions o;
  auto det = Make(o);
  const FastGridDetector* state = det.get();
  FeatureSet fs;
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(det->Detect({img}, ImageSide::kLeft, {}, &fs).ok());
  int empty_cells = 0;
  for (int n : state->last_cell_counts(ImageSide::kLeft)) empty_cells += (n == 0);
  std::printf("KITTI 06/000000 left: %zu features, %d of %d cells empty\n", fs.size(),
              empty_cells, o.grid_rows * o.grid_cols);
  EXPECT_GT(fs.size(), 400u);
  EXPECT_LE(empty_cells, 2);
}

}  // namespace
}  // namespace vo
