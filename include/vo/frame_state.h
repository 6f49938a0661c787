// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// FrameState: the working data of one stereo frame as it passes through the
// stages. The pipeline owns two (previous and current) and swaps them, so
// pyramids are built once per image and never copied (Doc 6.5 p.11).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "vo/types.h"

namespace vo {

struct FrameState {
  std::int64_t index = 0;
  double timestamp = 0.0;
  /// Level 0 is the rectified CV_8UC1 image; level k is pyrDown applied k times
  /// (pixel (u, v) at level 0 is (u / 2^k, v / 2^k) at level k: Level0ToLevel).
  std::vector<cv::Mat> left_pyramid;
  std::vector<cv::Mat> right_pyramid;
  FeatureSet left_features;    ///< detector output for the left image
  FeatureSet right_features;   ///< detector output for the right image (if used)
  std::vector<StereoFeature> stereo;  ///< triangulated features of this frame

  const cv::Mat& left() const { return left_pyramid.front(); }
  const cv::Mat& right() const { return right_pyramid.front(); }
  void ClearFeatures() {
    left_features.clear();
    right_features.clear();
    stereo.clear();
  }
};

/// Coordinates between pyramid levels. cv::pyrDown's 5-tap filter is centred
/// on the even pixels it keeps (pixel i of level 1 is the weighted mean of
/// level-0 pixels 2i-2 .. 2i+2; a ramp u at level 0 reads 2i there), so level-0
/// u is u / 2^k at level k. (Until session 6 the code used the area-averaging
/// mapping (u + 0.5) / 2^k - 0.5, which put every level-k position
/// (2^k - 1) / 2 level-0 px off: 0.5 px at level 1.)
inline double Level0ToLevel(double u, int k) { return u / static_cast<double>(1 << k); }
inline double LevelToLevel0(double u, int k) { return u * static_cast<double>(1 << k); }
inline Eigen::Vector2d Level0ToLevel(const Eigen::Vector2d& uv, int k) {
  return uv / static_cast<double>(1 << k);
}
inline Eigen::Vector2d LevelToLevel0(const Eigen::Vector2d& uv, int k) {
  return uv * static_cast<double>(1 << k);
}

/// Builds `levels` pyramid levels of `image` into `*pyramid`, reusing its
/// buffers when sizes match. levels >= 1.
void BuildPyramid(const cv::Mat& image, int levels, std::vector<cv::Mat>* pyramid);

}  // namespace vo
