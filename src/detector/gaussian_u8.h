// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// BRIEF's Gaussian smoothing (Johansson 3.5, Calonder's sigma 2) written here,
// byte for byte cv::GaussianBlur(src, dst, Size(k, k), sigma, sigma,
// BORDER_REFLECT_101) on CV_8UC1 images, in less time (issue 17; figures in
// docs/performance.md "Session 14").
//
// Why it can be exact: OpenCV's 8-bit Gaussian is its bit-exact fixed-point
// path, integer taps w_i summing to 256 and no rounding before the end,
//   dst = (sum_i sum_j w_i w_j src(y + i, x + j) + 2^15) >> 16,
// so any order of the two passes gives the same bytes. The taps are read from
// OpenCV's own response to a line (not recomputed from the formula), and each
// kernel checks itself against cv::GaussianBlur on a test image when it is
// made; a kernel that does not reproduce it, an image smaller than the
// kernel, a submatrix (OpenCV then reads the parent's pixels beyond the ROI)
// and an in-place call are left to cv::GaussianBlur.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace vo {
namespace internal {

class GaussianBlurU8 {
 public:
  /// ksize odd, >= 3; sigma > 0 (the BRIEF kernel: ksize = 2 ceil(3 sigma) + 1).
  GaussianBlurU8(int ksize, double sigma);

  /// The kernel for (ksize, sigma), made once per process and shared
  /// (thread-safe); a sigma that is not a positive number gets a kernel that
  /// always calls OpenCV.
  static const GaussianBlurU8& For(int ksize, double sigma);

  /// True when the own filter reproduces cv::GaussianBlur (the self-check).
  bool exact() const { return exact_; }
  const std::vector<std::uint16_t>& taps() const { return taps_; }

  /// *dst = the blurred src (CV_8UC1, non-empty). In place (dst holding
  /// src's data) goes to OpenCV; a dst that partly overlaps src is undefined,
  /// as for OpenCV. A null dst does nothing. Throws what cv::GaussianBlur
  /// throws (the fallback).
  void Apply(const cv::Mat& src, cv::Mat* dst) const;

 private:
  void ApplyOwn(const cv::Mat& src, cv::Mat* dst) const;

  int ksize_;
  double sigma_;
  std::vector<std::uint16_t> taps_;
  bool exact_ = false;
};

}  // namespace internal
}  // namespace vo
