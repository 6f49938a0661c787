// vo-test-libs: vo_core vo_detector_fast9
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The own FAST-9 maps (src/detector/fast9.h) against cv::FAST(TYPE_9_16):
// the same keypoints (position, response, order) in every cell of a grid at
// every threshold, with and without suppression, on real frames, noise and
// plateaus; every build's maps equal to the portable build's.
#include "detector/fast9.h"

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/data_dir.h"

namespace vo {
namespace internal {
namespace {

// cv::FAST on `cell` grown by 4 px (clipped), the keypoints inside `cell`, as
// fast_grid used them before the maps.
std::vector<Feature2D> OpenCvCell(const cv::Mat& image, const cv::Rect& cell, int t,
                                  bool nonmax) {
  const cv::Rect roi =
      cv::Rect(cell.x - 4, cell.y - 4, cell.width + 8, cell.height + 8) &
      cv::Rect(0, 0, image.cols, image.rows);
  std::vector<cv::KeyPoint> kps;
  cv::FAST(image(roi), kps, t, nonmax, cv::FastFeatureDetector::TYPE_9_16);
  std::vector<Feature2D> out;
  for (const cv::KeyPoint& kp : kps) {
    const double u = kp.pt.x + roi.x, v = kp.pt.y + roi.y;
    if (u < cell.x || u >= cell.x + cell.width || v < cell.y || v >= cell.y + cell.height) {
      continue;
    }
    Feature2D f;
    f.uv = Eigen::Vector2d(u, v);
    f.score = kp.response;
    out.push_back(f);
  }
  return out;
}

// The corners of `fast`'s maps in `cell` at t against cv::FAST's: the number
// compared, or -1 at the first difference (reported).
long CompareCell(const Fast9& fast, const cv::Mat& image, const cv::Rect& cell, int t,
                 bool nonmax, const std::string& kernel) {
  const std::vector<Feature2D> want = OpenCvCell(image, cell, t, nonmax);
  std::vector<Feature2D> got;
  fast.Collect(cell, t, nonmax, &got);
  EXPECT_EQ(got.size(), want.size())
      << kernel << " t " << t << " nonmax " << nonmax << " cell " << cell;
  if (got.size() != want.size()) return -1;
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].uv, want[i].uv) << kernel << " t " << t << " #" << i;
    EXPECT_EQ(got[i].score, want[i].score) << kernel << " t " << t << " #" << i;
    if (got[i].uv != want[i].uv || got[i].score != want[i].score) return -1;
  }
  return static_cast<long>(want.size());
}

// Every cell of a rows x cols grid of `image` (no border), thresholds from
// `floor` up and both suppression settings; returns the number of corners
// compared.
long CompareGrid(const cv::Mat& image, const std::string& kernel, int rows, int cols,
                 int floor = 0) {
  Fast9 fast;
  EXPECT_TRUE(fast.Compute(image, floor, kernel));
  long compared = 0;
  for (const int t : {0, 1, 2, 5, 10, 11, 20, 35, 60, 120, 254, 255}) {
    if (t < floor) continue;
    for (const bool nonmax : {true, false}) {
      for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < cols; ++c) {
          const int x0 = image.cols * c / cols, x1 = image.cols * (c + 1) / cols;
          const int y0 = image.rows * r / rows, y1 = image.rows * (r + 1) / rows;
          const long n =
              CompareCell(fast, image, cv::Rect(x0, y0, x1 - x0, y1 - y0), t, nonmax, kernel);
          if (n < 0) return compared;
          compared += n;
        }
      }
    }
  }
  return compared;
}

// A rows x cols grid inside `image`'s border `b`, each cell with its own floor
// (1 to 40).
std::vector<Fast9Cell> GridCells(const cv::Mat& image, int rows, int cols, int b) {
  std::vector<Fast9Cell> cells;
  const int w = image.cols - 2 * b, h = image.rows - 2 * b;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int x0 = b + w * c / cols, x1 = b + w * (c + 1) / cols;
      const int y0 = b + h * r / rows, y1 = b + h * (r + 1) / rows;
      cells.push_back({cv::Rect(x0, y0, x1 - x0, y1 - y0), 1 + (7 * (r * cols + c) + 3 * r) % 40});
    }
  }
  return cells;
}

// The maps made for GridCells, read at each cell's floor and above.
long CompareCellFloors(const cv::Mat& image, const std::string& kernel, int rows, int cols,
                       int b) {
  const std::vector<Fast9Cell> cells = GridCells(image, rows, cols, b);
  Fast9 fast;
  EXPECT_TRUE(fast.Compute(image, cells, kernel));
  long compared = 0;
  for (const Fast9Cell& cell : cells) {
    for (const int t : {cell.floor, cell.floor + 1, cell.floor + 9}) {
      for (const bool nonmax : {true, false}) {
        const long n = CompareCell(fast, image, cell.rect, t, nonmax, kernel);
        if (n < 0) return compared;
        compared += n;
      }
    }
  }
  return compared;
}

cv::Mat NoiseAndPlateaus(int rows, int cols, unsigned seed) {
  cv::Mat image(rows, cols, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::Mat smooth;
  cv::GaussianBlur(image, smooth, cv::Size(5, 5), 1.2);
  smooth(cv::Rect(0, 0, cols / 2, rows)).copyTo(image(cv::Rect(0, 0, cols / 2, rows)));
  image(cv::Rect(cols / 2, rows / 4, cols / 8, rows / 4)).setTo(255);
  image(cv::Rect(cols / 2 + cols / 6, rows / 2, cols / 8, rows / 3)).setTo(0);
  image(cv::Rect(cols / 4, rows / 3, 5, 5)).setTo(128);
  return image;
}

TEST(Fast9, EveryBuildFindsOpenCvsCornersOnNoiseAndPlateaus) {
  // Widths around the vector steps (32, 64) and odd sizes.
  for (const cv::Size size : {cv::Size(211, 97), cv::Size(70, 40), cv::Size(64 + 6, 20),
                              cv::Size(13, 9), cv::Size(7, 7), cv::Size(6, 30)}) {
    const cv::Mat image = NoiseAndPlateaus(size.height, size.width, 7u + size.width);
    for (const std::string& kernel : Fast9::Kernels()) {
      CompareGrid(image, kernel, 3, 4);
      CompareGrid(image, kernel, 3, 4, 10);
      if (size.width > 20) CompareCellFloors(image, kernel, 3, 4, 4);
    }
  }
}

TEST(Fast9, EveryBuildFindsOpenCvsCornersOnRealFrames) {
  const std::string dir = testing::SharedDataDir() + "/kitti-06-000-050";
  const std::string left = dir + "/image_0/000000.png", right = dir + "/image_1/000020.png";
  if (!std::filesystem::exists(left) || !std::filesystem::exists(right)) {
    GTEST_SKIP() << "needs the KITTI frames in " << dir;
  }
  for (const std::string& path : {left, right}) {
    const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty()) << path;
    cv::Mat half;
    cv::pyrDown(image, half);
    for (const std::string& kernel : Fast9::Kernels()) {
      EXPECT_GT(CompareGrid(image, kernel, 4, 8), 10000) << kernel;
      EXPECT_GT(CompareGrid(image, kernel, 4, 8, 20), 1000) << kernel;
      CompareGrid(half, kernel, 4, 8);
      CompareGrid(half, kernel, 4, 8, 11);
      EXPECT_GT(CompareCellFloors(image, kernel, 4, 8, 28), 10000) << kernel;
      CompareCellFloors(half, kernel, 4, 8, 14);
    }
  }
}

TEST(Fast9, EveryBuildMakesThePortableMaps) {
  const cv::Mat image = NoiseAndPlateaus(120, 333, 99u);
  for (const int floor : {0, 7, 30}) {
    Fast9 reference;
    ASSERT_TRUE(reference.Compute(image, floor, "portable"));
    EXPECT_GT(cv::countNonZero(reference.peak()), 100) << floor;
    for (const std::string& kernel : Fast9::Kernels()) {
      Fast9 fast;
      ASSERT_TRUE(fast.Compute(image, floor, kernel));
      EXPECT_EQ(cv::countNonZero(fast.strength() != reference.strength()), 0) << kernel;
      EXPECT_EQ(cv::countNonZero(fast.peak() != reference.peak()), 0) << kernel;
    }
  }
  const std::vector<Fast9Cell> cells = GridCells(image, 3, 5, 9);
  Fast9 reference;
  ASSERT_TRUE(reference.Compute(image, cells, "portable"));
  for (const std::string& kernel : Fast9::Kernels()) {
    Fast9 fast;
    ASSERT_TRUE(fast.Compute(image, cells, kernel));
    EXPECT_EQ(cv::countNonZero(fast.strength() != reference.strength()), 0) << kernel;
    EXPECT_EQ(cv::countNonZero(fast.peak() != reference.peak()), 0) << kernel;
  }
}

TEST(Fast9, RefusesWhatItCannotMap) {
  Fast9 fast;
  EXPECT_FALSE(fast.Compute(cv::Mat(20, 20, CV_16UC1, cv::Scalar(0))));
  EXPECT_FALSE(fast.Compute(cv::Mat(20, 20, CV_8UC1, cv::Scalar(0)), 0, "no-such-build"));
  std::vector<Feature2D> out;
  fast.Collect(cv::Rect(0, 0, 10, 10), 5, true, &out);  // no maps yet: nothing
  EXPECT_TRUE(out.empty());
  ASSERT_TRUE(fast.Compute(NoiseAndPlateaus(40, 50, 3u)));
  fast.Collect(cv::Rect(-20, -20, 10, 10), 5, true, &out);  // outside the image
  fast.Collect(cv::Rect(45, 35, 100, 100), 1, false, nullptr);
  EXPECT_TRUE(out.empty());
}

TEST(Fast9, IsInUseWhereAVectorBuildRuns) {
  const bool vector_build = Fast9::Kernels().front() != "portable";
  EXPECT_EQ(Fast9::Available(), vector_build);
}

}  // namespace
}  // namespace internal
}  // namespace vo
