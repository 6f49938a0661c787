// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// RANSAC fundamental-matrix verification in time (Johansson 3.7.2 "F estimated
// with RANSAC"): for each of the four image combinations
//   0: curr-left  <-> prev-left     1: curr-right <-> prev-right
//   2: curr-left  <-> prev-right    3: curr-right <-> prev-left   (diagonals)
// a fundamental matrix x_prev^T F x_curr = 0 is found by RANSAC over
// normalised 8-point minimal sets with rank-2 enforcement and refitted on all
// inliers; a correspondence is an inlier of a combination when BOTH symmetric
// epipolar distances are <= threshold (2 px in the thesis). It survives when it
// is an inlier in all four combinations (consensus "all", the thesis) or in at
// least three ("majority").
//
// DETERMINISM: std::mt19937 seeded with `seed` at EVERY Reject() call, with our
// own rejection sampling for indices (std::uniform_int_distribution differs
// between standard libraries), so a given input always gives the same mask.
//
// POLICY when the test cannot be made (documented, counted, never silent):
// * fewer than 8 active correspondences: the mask is left unchanged
//   (cannot test), OK, counter too_few_frames;
// * any combination whose best model has fewer than `min_inliers` inliers
//   ("no consensus"): nothing is cleared, OK, counter no_consensus_frames.
//   Clearing everything would turn an undecidable frame into lost tracking.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "vo/config.h"
#include "vo/outlier_rejector.h"

namespace vo {

struct RansacFOptions {
  double threshold = 2.0;        ///< px, max symmetric epipolar distance of an inlier, > 0
  std::string consensus = "all"; ///< "all" (inlier in all 4 combinations) | "majority" (>= 3)
  int max_iterations = 1000;     ///< RANSAC iterations cap per combination, >= 1
  double confidence = 0.999;     ///< adaptive stop: P(an all-inlier sample was drawn), (0, 1)
  int seed = 1;                  ///< std::mt19937 seed, re-applied at every Reject()
  int min_inliers = 15;          ///< fewer in a combination = no consensus, >= 8
  bool refit = true;             ///< refit F on all inliers (then re-classify)

  template <class V>
  void ForEachField(V& v) {
    v("threshold", threshold);
    v("consensus", consensus);
    v("max_iterations", max_iterations);
    v("confidence", confidence);
    v("seed", seed);
    v("min_inliers", min_inliers);
    v("refit", refit);
  }
  Status Validate() const {
    VO_VALIDATE(threshold > 0.0, "threshold", threshold);
    VO_VALIDATE(consensus == "all" || consensus == "majority", "consensus", consensus);
    VO_VALIDATE(max_iterations >= 1, "max_iterations", max_iterations);
    VO_VALIDATE(confidence > 0.0 && confidence < 1.0, "confidence", confidence);
    VO_VALIDATE(min_inliers >= 8, "min_inliers", min_inliers);
    return OkStatus();
  }
};

/// Result of the last Reject() plus counters since construction/Reset().
struct RansacFStats {
  int input_active = 0;                 ///< entries that were 1 on input
  int kept = 0;                         ///< entries still 1 on output
  std::array<int, 4> inliers{};         ///< per combination (order in the header comment)
  std::array<int, 4> iterations{};      ///< RANSAC iterations run per combination
  /// Final F per combination (x_prev^T F x_curr = 0); zero until tested
  /// (Eigen matrices are not value-initialised by {}).
  std::array<Eigen::Matrix3d, 4> F = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(),
                                      Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
  bool tested = false;                  ///< false: too few points or no consensus
  std::int64_t too_few_frames = 0;      ///< calls with < 8 active correspondences
  std::int64_t no_consensus_frames = 0; ///< calls where a combination had no consensus
};

/// The "ransac_f" rejector's own interface, returned by MakeRansacFRejector
/// (one created by name from a config is this type too): an OutlierRejector
/// plus the statistics of its last call.
class RansacFRejector : public OutlierRejector {
 public:
  virtual const RansacFStats& stats() const = 0;
};

/// Creates the "ransac_f" rejector (phase kBeforeFit).
StatusOr<std::unique_ptr<RansacFRejector>> MakeRansacFRejector(const RansacFOptions& options = {});

/// Normalised 8-point algorithm (Hartley) with rank-2 enforcement on n >= 8
/// correspondences, x_prev^T F x_curr = 0. Returns false for degenerate input.
bool FundamentalEightPoint(const std::vector<Eigen::Vector2d>& x_curr,
                           const std::vector<Eigen::Vector2d>& x_prev, Eigen::Matrix3d* F);

}  // namespace vo
