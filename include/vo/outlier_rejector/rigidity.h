// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// "rigidity": rigidity test #1 (Doc 6.5 p.24, Matthies thesis 5.2.1), phase
// kBeforeFit. A rigid motion preserves distances, so for every pair (i, j) of
// correspondences the change of the 3-D distance between the previous points
// P and the current points Q is compared with its propagated uncertainty:
//   Delta_ij = |Q_i - Q_j| - |P_i - P_j|,
//   sigma_ij^2 = u^T (Sigma_Pi + Sigma_Pj) u + v^T (Sigma_Qi + Sigma_Qj) v,
//   u = (P_i - P_j)/|P_i - P_j|, v = (Q_i - Q_j)/|Q_i - Q_j| (first order),
//   a_ij = Delta_ij^2 / sigma_ij^2   (~ chi-square(1) for two inliers).
// Each feature's score A_i aggregates its a_ij over the surviving partners
// ("mean" = Larry's sum A_i normalised by the partner count, so one threshold
// fits any number of features; or "median", robust when many partners are
// outliers). The worst feature is removed while its score exceeds
// `threshold`, and the scores are updated (Doc 6.5 p.24: "reject worst
// offending features & recalculate").
#pragma once

#include <memory>
#include <string>

#include "vo/config.h"
#include "vo/outlier_rejector.h"
#include "vo/status.h"

namespace vo {

struct RigidityOptions {
  /// Remove the worst feature while its score exceeds this. The score of an
  /// inlier among inliers is ~1 for "mean" (chi-square(1) mean) and ~0.45 for
  /// "median"; 4 leaves room for covariances that are off by 2x in sigma. > 0.
  double threshold = 4.0;
  /// "mean" or "median" of a_ij over a feature's surviving partners.
  std::string score = "mean";
  /// 0: all n(n-1)/2 pairs. > 0: each feature is paired with this many random
  /// partners (deterministic from `seed`), O(n * max_partners). >= 0.
  int max_partners = 0;
  int seed = 1;  ///< seed of the partner subsampling
  /// Stop removing when this many features remain, >= 2.
  int min_inliers = 3;

  template <class V>
  void ForEachField(V& v) {
    v("threshold", threshold);
    v("score", score);
    v("max_partners", max_partners);
    v("seed", seed);
    v("min_inliers", min_inliers);
  }
  Status Validate() const {
    VO_VALIDATE(threshold > 0.0, "threshold", threshold);
    VO_VALIDATE(score == "mean" || score == "median", "score", score);
    VO_VALIDATE(max_partners >= 0, "max_partners", max_partners);
    VO_VALIDATE(min_inliers >= 2, "min_inliers", min_inliers);
    return OkStatus();
  }
};

/// Registry name "rigidity". Correspondences with non-finite points or
/// covariances are marked outliers first.
StatusOr<std::unique_ptr<OutlierRejector>> MakeRigidityRejector(
    const RigidityOptions& options = {});

}  // namespace vo
