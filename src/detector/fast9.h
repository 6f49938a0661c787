// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// FAST-9 on the 16-pixel circle (Rosten and Drummond; Johansson 3.4.1) as
// cv::FAST(image, kps, t, nonmax, TYPE_9_16) finds it, computed once per
// image for every threshold (issue 17: fast_grid called cv::FAST once per
// grid cell, 64 times per stereo frame, a fifth of johansson's time).
//
// Why one map serves every threshold. Let M(p) be the largest m such that 9
// contiguous circle pixels are all brighter than p by at least m, or all
// darker by at least m (0 when none is). p is a corner at threshold t exactly
// when M(p) > t (the segment test's strict inequality), and cv::FAST's score
// (cornerScore<16>: max(t, strongest arc) - 1) is M(p) - 1 at every t at
// which p is a corner. Its 3 x 3 non-max suppression keeps a corner whose
// score beats all 8 neighbours' scores, a neighbour that is no corner at t
// counting 0: for t >= 0 that is M(p) > max(t, 1) and M(p) > M(q) for every
// neighbour q (a neighbour with M(q) <= t < M(p) loses anyway). So the peak
// map P(p) = M(p) where M(p) beats its 8 neighbours (else 0) is made once and
// a cell at threshold t keeps P(p) > max(t, 1), in row-major order, which is
// the order cv::FAST emits its keypoints in.
//
// The own maps are used only where this CPU runs a vector build (AVX2 or
// AVX-512BW) and that build reproduced cv::FAST on a test image at the first
// call (Available()); elsewhere fast_grid calls cv::FAST as before.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vo/types.h"

namespace vo {
namespace internal {

/// A sub-frame the maps are made for and the lowest threshold it will be
/// read at.
struct Fast9Cell {
  cv::Rect rect;
  int floor = 0;
};

class Fast9 {
 public:
  /// True when the fastest build this CPU runs is a vector build and it
  /// reproduced cv::FAST's keypoints (positions, scores, order) in a
  /// self-check on a test image, run once per process (thread-safe).
  static bool Available();

  /// The builds this CPU runs, the one Compute uses first ("avx512bw",
  /// "avx2", "portable"); the portable build is the reference the others are
  /// tested against (one scalar pixel at a time: too slow to replace cv::FAST).
  static std::vector<std::string> Kernels();

  /// Makes M and P of `image` (CV_8UC1; any size: an image smaller than 7 x 7
  /// has no corner) in this object's buffers, kept between calls, for the
  /// given cells at thresholds from each one's floor up: M is kept where it
  /// exceeds the lowest floor of the cells that reach the pixel (a cell
  /// reaches 1 px beyond its rectangle, as far as its suppression looks), 0
  /// elsewhere, which lets the vector builds skip the pixels whose compass
  /// points rule out a corner above it and the image outside every cell.
  /// `kernel` names a build from Kernels(); empty: the first. Returns false
  /// (maps untouched) for an unknown kernel or an image that is not CV_8UC1.
  bool Compute(const cv::Mat& image, const std::vector<Fast9Cell>& cells,
               const std::string& kernel = std::string());
  /// The whole image as one cell.
  bool Compute(const cv::Mat& image, int floor = 0, const std::string& kernel = std::string());

  /// Appends to *out the corners that cv::FAST(image(roi), kps, threshold,
  /// nonmax, TYPE_9_16) finds with centres inside `cell` (a rectangle inside
  /// a cell given to Compute, `threshold` at least that cell's floor), where roi is `cell`
  /// grown by 4 px and clipped to the image (FAST skips 3 px at a ROI's edges,
  /// its suppression looks 1 px further), in cv::FAST's order, uv in image
  /// pixels and score cv::FAST's response. `cell` is clipped to the image;
  /// `threshold` up to 255 (fast_grid's clamp keeps it in [1, 254]; above 255
  /// nothing is found, where cv::FAST's vector path reads it modulo 256).
  void Collect(const cv::Rect& cell, int threshold, bool nonmax,
               std::vector<Feature2D>* out) const;

  const cv::Mat& strength() const { return strength_; }  ///< M, CV_8UC1
  const cv::Mat& peak() const { return peak_; }          ///< P, CV_8UC1

 private:
  cv::Mat strength_, peak_;
  std::vector<int> cover_;             // scratch: the cells that reach a row
  std::vector<std::uint8_t> floors_;   // scratch: a row's floor per column
};

}  // namespace internal
}  // namespace vo
