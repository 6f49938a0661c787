// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// BRIEF binary descriptor (Calonder et al. 2010; Johansson 3.5.1): the image is
// smoothed, then 256 intensity comparisons between seeded-random point pairs in
// a square patch around the feature give 256 bits = 32 bytes. Matching uses the
// Hamming distance (XOR + popcount, Johansson 3.5.1 last paragraph).
// Implemented in src/detector/brief.cpp (component vo_detector_brief).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vo/config.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {

constexpr int kBriefBytes = 32;  ///< 256 tests

struct BriefOptions {
  int patch_size = 48;          ///< px, side of the sampling patch (Calonder's S), [16, 96]
  double smoothing_sigma = 2.0; ///< px, Gaussian pre-smoothing (Calonder: 2), [0, 5]; 0 = none
  int seed = 12345;             ///< seed of the point-pair pattern (std::mt19937)
  template <class V>
  void ForEachField(V& v) {
    v("patch_size", patch_size);
    v("smoothing_sigma", smoothing_sigma);
    v("seed", seed);
  }
  Status Validate() const {
    VO_VALIDATE(patch_size >= 16 && patch_size <= 96, "patch_size", patch_size);
    VO_VALIDATE(smoothing_sigma >= 0.0 && smoothing_sigma <= 5.0, "smoothing_sigma",
                smoothing_sigma);
    return OkStatus();
  }
};

/// Computes BRIEF descriptors. Immutable after Create(); thread-safe.
class BriefExtractor {
 public:
  static StatusOr<BriefExtractor> Create(const BriefOptions& options = {});

  /// Minimum distance (px) of a feature from every image edge for its patch to
  /// fit (after rounding uv to the nearest pixel).
  int border() const { return half_; }
  const BriefOptions& options() const { return options_; }

  /// Smooths a CV_8UC1 image with the configured Gaussian (copy when sigma = 0).
  Status Smooth(const cv::Mat& image, cv::Mat* smoothed) const;

  /// Describes one feature on an already smoothed image. Returns false (and
  /// writes nothing) when the patch does not fit inside the image.
  bool DescribeSmoothed(const cv::Mat& smoothed, double u, double v,
                        std::uint8_t out[kBriefBytes]) const;

  /// Smooths `image`, describes every feature, DROPS those whose patch does not
  /// fit (order of the rest kept), and writes an N x 32 CV_8U matrix.
  Status Compute(const cv::Mat& image, std::vector<Feature2D>* features,
                 cv::Mat* descriptors) const;
  /// The same, smoothing into the caller's `scratch` image, which keeps its
  /// buffer from call to call (a detector owns one: no per-frame allocation).
  /// Output identical to Compute() above.
  Status Compute(const cv::Mat& image, std::vector<Feature2D>* features, cv::Mat* descriptors,
                 cv::Mat* scratch) const;

  /// One binary test: bit = I(centre + (du1, dv1)) < I(centre + (du2, dv2)).
  struct Test {
    int du1, dv1, du2, dv2;
  };
  /// The 256 tests, offsets (px) from the patch centre.
  const std::vector<Test>& pattern() const { return pattern_; }

 private:
  BriefExtractor() = default;
  BriefOptions options_;
  int half_ = 0;
  std::vector<Test> pattern_;
};

/// Hamming distance between two 32-byte descriptors (4 x 64-bit popcount).
int HammingDistance(const std::uint8_t* a, const std::uint8_t* b);

/// Hamming distances from `query` to n descriptors: out[k] =
/// HammingDistance(query, rows[k]). One call per candidate list instead of one
/// per pair (the single-pair function is dispatched at load time and cannot be
/// inlined into a matcher's loop).
void HammingDistances(const std::uint8_t* query, const std::uint8_t* const* rows, int n,
                      int* out);

}  // namespace vo
