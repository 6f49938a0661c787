// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/frame_state.h"

#include <opencv2/imgproc.hpp>

namespace vo {

void BuildPyramid(const cv::Mat& image, int levels, std::vector<cv::Mat>* pyramid) {
  if (levels < 1) levels = 1;
  pyramid->resize(static_cast<std::size_t>(levels));
  image.copyTo((*pyramid)[0]);
  for (int k = 1; k < levels; ++k) {
    const cv::Mat& src = (*pyramid)[static_cast<std::size_t>(k - 1)];
    if (src.cols < 2 || src.rows < 2) {
      pyramid->resize(static_cast<std::size_t>(k));
      return;
    }
    cv::pyrDown(src, (*pyramid)[static_cast<std::size_t>(k)]);
  }
}

}  // namespace vo
