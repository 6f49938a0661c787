// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// A minimal exact scene for pipeline tests: a textured fronto-parallel plane
// at depth Z seen by a camera translating along x in whole-pixel steps, so
// every image is an exact crop of one texture.
#pragma once

#include <opencv2/imgproc.hpp>

#include "vo/camera.h"
#include "vo/types.h"

namespace vo {
namespace testing {

struct ShiftedPlane {
  StereoCamera camera;
  double depth = 2.0;           ///< m
  double step_m = 0.04;         ///< camera x motion per frame, m
  cv::Mat texture;

  ShiftedPlane() {
    camera.fx = camera.fy = 500;
    camera.cx = 159.5;
    camera.cy = 119.5;
    camera.baseline = 0.1;  // 25 px disparity at 2 m
    camera.width = 320;
    camera.height = 240;
    cv::RNG rng(7);
    texture.create(300, 1400, CV_32FC1);
    rng.fill(texture, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(texture, texture, cv::Size(0, 0), 2.0);
    cv::normalize(texture, texture, 0, 255, cv::NORM_MINMAX);
    texture.convertTo(texture, CV_8UC1);
  }
  int PixelsPerStep() const { return static_cast<int>(camera.fx * step_m / depth + 0.5); }
  int Disparity() const { return static_cast<int>(camera.fx * camera.baseline / depth + 0.5); }

  StereoFrame Frame(int k) const {
    StereoFrame f;
    f.index = k;
    f.timestamp = 0.1 * k;
    const int x0 = 20 + k * PixelsPerStep();
    f.left = texture(cv::Rect(x0, 20, camera.width, camera.height)).clone();
    f.right = texture(cv::Rect(x0 + Disparity(), 20, camera.width, camera.height)).clone();
    return f;
  }
};

}  // namespace testing
}  // namespace vo
