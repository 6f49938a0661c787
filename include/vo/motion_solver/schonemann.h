// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// "schonemann": closed-form weighted absolute orientation by SVD (Doc 6.5 p.27,
// Matthies thesis B.1, Yang's Schoneman_least_middian_square()), the initial
// least-squares fit (step 5) that seeds the ML refinement.
//
// This header also exposes the small 3-D building blocks shared by the
// 3-D/3-D solvers (ml, lm_cloud): gathering and checking the inlier points, the
// closed-form fit, Matthies' motion information matrix and the conversion of
// his (Theta, T) covariance into the types.h convention.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vo/config.h"
#include "vo/motion_solver.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {

struct SchonemannOptions {
  /// Point weights: "covariance" w = 1/(det Sigma_prev + det Sigma_curr) (Matthies
  /// thesis, Doc 6.5 p.25/27), "yang" w = 1/(|Q| + |P|) (Yang's code, p.27),
  /// "uniform" w = 1.
  std::string weighting = "covariance";
  /// Minimum number of inlier correspondences, >= 3.
  int min_points = 3;
  /// The fit fails when the propagated rotation standard deviation (largest
  /// axis, rad) exceeds this: the motion is not observable from these points
  /// (e.g. all points at 1 km). 0 disables the check. >= 0.
  double max_rotation_sigma = 0.1;
  /// As above for the translation (largest axis, metres). 0 disables. >= 0.
  double max_translation_sigma = 1.0;

  template <class V>
  void ForEachField(V& v) {
    v("weighting", weighting);
    v("min_points", min_points);
    v("max_rotation_sigma", max_rotation_sigma);
    v("max_translation_sigma", max_translation_sigma);
  }
  Status Validate() const {
    VO_VALIDATE(weighting == "covariance" || weighting == "yang" || weighting == "uniform",
                "weighting", weighting);
    VO_VALIDATE(min_points >= 3, "min_points", min_points);
    VO_VALIDATE(max_rotation_sigma >= 0.0, "max_rotation_sigma", max_rotation_sigma);
    VO_VALIDATE(max_translation_sigma >= 0.0, "max_translation_sigma", max_translation_sigma);
    return OkStatus();
  }
};

/// Registry name "schonemann". Covariance (covariance_valid = true): the
/// first-order covariance of this weighted least-squares estimator, the
/// sandwich H^-1 (sum w^2 J^T C J) H^-1 with H = sum w J^T J,
/// C = Sigma_Q + R Sigma_P R^T, converted to the types.h convention (see
/// docs/motion.md for the measured NEES). Linearisation only; it ignores the
/// non-Gaussian tails of far-point triangulation.
StatusOr<std::unique_ptr<MotionSolver>> MakeSchonemannSolver(
    const SchonemannOptions& options = {});

}  // namespace vo
