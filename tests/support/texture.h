// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// A random texture of grey rectangles and discs on grey 110 (w * h / 250
// shapes), for tests that need image content with corners; callers blur it
// to taste.
#pragma once

#include <random>

#include <opencv2/imgproc.hpp>

namespace vo {
namespace testing {

inline cv::Mat RandomShapes(int w, int h, unsigned seed) {
  cv::Mat img(h, w, CV_8UC1, cv::Scalar(110));
  std::mt19937 rng(seed);
  auto uni = [&](int lo, int hi) { return lo + static_cast<int>(rng() % (hi - lo + 1)); };
  for (int i = 0; i < w * h / 250; ++i) {
    const cv::Point p(uni(0, w - 1), uni(0, h - 1));
    const cv::Scalar g(uni(0, 255));
    if (i % 2) {
      cv::rectangle(img, cv::Rect(p.x, p.y, uni(3, 20), uni(3, 20)), g, cv::FILLED);
    } else {
      cv::circle(img, p, uni(2, 9), g, cv::FILLED, cv::LINE_AA);
    }
  }
  return img;
}

}  // namespace testing
}  // namespace vo
