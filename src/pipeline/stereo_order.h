// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Is the stereo pair given in the wrong order? In a rectified pair a scene
// point sits further left in the right image (u_right = u_left - d, d > 0,
// camera.h). With image_0 and image_1 swapped every disparity is negative:
// each stereo matcher (positive disparities only) finds only chance matches
// and every frame fails with "too few temporal matches", which does not say
// what is wrong (issue 14, rough edges). This check measures the dominant
// horizontal shift of the right image against the left one in horizontal
// strips (phase correlation; the lower strips see the nearest ground and the
// largest disparities) and calls the pair swapped when the strips with a clear
// shift agree that it is positive.
#pragma once

#include <opencv2/core.hpp>

namespace vo {
namespace internal {

struct StereoOrderVerdict {
  int strips_measured = 0;  ///< strips whose shift was clear (response, >= 1 px)
  int strips_positive = 0;  ///< ... of which with right - left shift > 0 (swapped)
  bool swapped = false;     ///< >= 2 measured strips and >= 3/4 of them positive
};

/// left, right: same-size CV_8UC1 images of one stereo pair (anything else:
/// a verdict of nothing measured).
StereoOrderVerdict CheckStereoOrder(const cv::Mat& left, const cv::Mat& right);

}  // namespace internal
}  // namespace vo
