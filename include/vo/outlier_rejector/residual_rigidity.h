// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// "residual_rigidity": rigidity test #2 (Doc 6.5 p.30, Matthies thesis p.159),
// phase kAfterFit. With the fitted motion (R, T) = T_curr_prev each point's
// error e = Q - R P - T is compared with its standard deviation:
//   Cov(e) ~ Sigma_Q + R Sigma_P R^T - J Sigma_M J^T,
// the last term being (approximately) the part of the error the fit itself
// absorbed (the residual of a least-squares fit is smaller than the raw
// error): J = de/d delta = [ -[R P + T]x , I ] for the types.h right
// perturbation delta of T_prev_curr and Sigma_M = MotionEstimate::covariance.
// The difference is clamped so that every eigenvalue stays at least
// `min_variance_fraction` of the corresponding raw value (it must stay
// positive). A point is bad when |e_k| > K sigma_k on any axis ("per_axis",
// Doc 6.5 p.30: "sigma = a diagonal element") or when sqrt(e^T Cov^-1 e) > K
// ("mahalanobis"). worst_only removes only the worst bad point per call (the
// pipeline refits after each call, Doc 6.5 p.30 "reject worst offender, then
// return to some earlier step").
#pragma once

#include <memory>
#include <string>

#include "vo/config.h"
#include "vo/outlier_rejector.h"
#include "vo/status.h"

namespace vo {

struct ResidualRigidityOptions {
  double k_sigma = 3.0;           ///< K, > 0
  std::string test = "per_axis";  ///< "per_axis" or "mahalanobis"
  bool worst_only = true;         ///< remove only the worst bad point per call
  /// Subtract the motion's contribution J Sigma_M J^T (needs a valid motion
  /// covariance; skipped otherwise).
  bool subtract_motion = true;
  /// Clamp of the eigenvalues of the residual covariance, fraction of the raw
  /// Sigma_Q + R Sigma_P R^T eigenvalues, in (0, 1].
  double min_variance_fraction = 0.1;
  /// Never leave fewer than this many inliers, >= 0.
  int min_inliers = 3;
  /// Not in the seeds (issue 16, session 8): scale K by max(1, m / m0), m the
  /// median score of this call's points and m0 the median of the score for
  /// correctly modelled Gaussian errors (mahalanobis: sqrt of chi^2_3's
  /// median 2.366 = 1.538; per_axis: the median of the largest of three
  /// |N(0,1)|, 1.394). On a frame whose errors are all larger than the
  /// covariances say (blur, noise) the test then removes the points that
  /// stand out from that frame's own scatter instead of most of the frame.
  bool robust_scale = false;
  /// Where the error is measured (not in the seeds, session 25): "3d" is
  /// Doc 6.5 p.30's e = Q - R P - T with Sigma_Q + R Sigma_P R^T; "image" is
  /// the same error as (uL, vL, uR) pixels, Q's projection minus the
  /// projection of R P + T, each covariance (and the fit's share) carried
  /// through the projection's Jacobian. The pixel noise is Gaussian where the
  /// 3-D error is skewed along depth, so the 3-D test removes more of one
  /// side of the scale error than of the other (synthetic drive, 5 DN: the
  /// 3-D test at the true motion lengthens a fit's path by 0.05 %). A point
  /// at or behind either camera plane is tested in 3-D.
  std::string space = "3d";

  template <class V>
  void ForEachField(V& v) {
    v("k_sigma", k_sigma);
    v("test", test);
    v("worst_only", worst_only);
    v("subtract_motion", subtract_motion);
    v("min_variance_fraction", min_variance_fraction);
    v("min_inliers", min_inliers);
    v("robust_scale", robust_scale);
    v("space", space);
  }
  Status Validate() const {
    VO_VALIDATE(k_sigma > 0.0, "k_sigma", k_sigma);
    VO_VALIDATE(test == "per_axis" || test == "mahalanobis", "test", test);
    VO_VALIDATE(min_variance_fraction > 0.0 && min_variance_fraction <= 1.0,
                "min_variance_fraction", min_variance_fraction);
    VO_VALIDATE(min_inliers >= 0, "min_inliers", min_inliers);
    VO_VALIDATE(space == "3d" || space == "image", "space", space);
    return OkStatus();
  }
};

/// Registry name "residual_rigidity". A motion with success = false rejects
/// nothing (there are no residuals to judge). Non-finite points or covariances
/// are marked outliers.
StatusOr<std::unique_ptr<OutlierRejector>> MakeResidualRigidityRejector(
    const ResidualRigidityOptions& options = {});

}  // namespace vo
