// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// "ml": Matthies' iterative maximum-likelihood motion refinement (Doc 6.5 p.25
// step 6, p.26 "Big iteration" p.28; Matthies thesis B.6-B.11, which are not
// in the seeds and are re-derived in src/motion_solver/motion3d.h / ml.cpp).
//
// residual = "3d" (faithful Matthies): minimise sum e^T W e with
//   e = Q - R P - T, W = (Sigma_Q + R Sigma_P R^T)^-1, (R, T) = T_curr_prev,
//   by Gauss-Newton on R = Exp(dtheta) R0, T = T0 + dT.
// residual = "reprojection" (the "reprojection refinement" improvement):
//   minimise the stereo reprojection error in pixels of every point in BOTH
//   frames, 4 residuals (uL vL uR vR) per point per frame, whitened by the 2x2
//   pixel covariances. Because the previous-frame point is itself only
//   measured, each point's 3-D position X (previous frame) is a nuisance
//   parameter: residuals pi(X) - z_prev and pi(R X + T) - z_curr; the points
//   are eliminated with the Schur complement each iteration (a two-frame
//   bundle adjustment). Fixing X = P and using only the 4 current residuals
//   would ignore the previous frame's noise and make the covariance ~2x too
//   small, which is why both frames are used.
// Stops when |dtheta| (rad) + |dT| / max(|T|, translation_scale) < threshold;
// failure after max_iterations. Covariance: Sigma_M = H^-1 (thesis B.11; for
// "reprojection" the inverse Schur complement), mapped to the types.h right
// perturbation of T_prev_curr with motion3d::MatthiesToRightPerturbation().
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include "vo/config.h"
#include "vo/motion_solver.h"
#include "vo/motion_solver/schonemann.h"
#include "vo/status.h"

namespace vo {

struct MlOptions {
  /// "3d" (Matthies, default) or "reprojection" (see above).
  std::string residual = "3d";
  /// Maximum Gauss-Newton iterations, >= 1; not converged by then → failure.
  int max_iterations = 50;
  /// Convergence: |dtheta| (rad) + |dT| / max(|T|, translation_scale) below
  /// this (Doc 6.5 p.28). > 0.
  double convergence_threshold = 1e-7;
  /// Metres; floor of |T| in the fractional translation change so that a
  /// standing-still motion can converge. > 0.
  double translation_scale = 1e-3;
  /// Minimum number of inlier correspondences, >= 3.
  int min_points = 3;
  /// Options of the internal Schonemann fit used when the problem has no
  /// initial estimate (weighting, observability limits).
  std::string initial_weighting = "covariance";  ///< as SchonemannOptions::weighting
  double max_rotation_sigma = 0.1;      ///< rad, 0 disables (as Schonemann)
  double max_translation_sigma = 1.0;   ///< m, 0 disables (as Schonemann)
  /// Online self-calibration of a constant stereo disparity offset delta (px),
  /// residual "reprojection" only (not part of Matthies' method; default off).
  /// Model: the measured right column is uR = ideal uR + delta in both frames
  /// (measured disparity = true disparity - delta), e.g. a small cx or
  /// rectification error of the calibration. delta is a 7th parameter of the
  /// two-frame bundle adjustment with a Gaussian prior N(running estimate,
  /// running sigma^2); after each frame the prior is replaced by the frame's
  /// posterior (recursive least squares on delta; the frame's information is
  /// its Schur complement with the motion and points eliminated), its sigma
  /// never below disparity_offset_min_sigma. A refit of the same frame (the
  /// pipeline's kAfterFit loop) reuses the prior of that frame, so no frame
  /// counts twice. Reset() restarts from the initial prior. Image data only.
  /// (In "3d" the points would have to be rescaled by delta, which shrinks the
  /// residuals trivially and biases delta; in pixels there is no such effect.)
  bool estimate_disparity_offset = false;
  double disparity_offset_initial = 0.0;  ///< px, prior mean at start/Reset, finite
  double disparity_offset_sigma = 0.5;    ///< px, prior sigma at start/Reset, > 0
  double disparity_offset_min_sigma = 0.02;  ///< px, floor of the running sigma, > 0
  /// px, >= 0 (0 = off): while the running estimate's magnitude is below it,
  /// each frame's fit gets the no-offset prior N(0, running sigma^2) instead
  /// (the frame's evidence still updates the running estimate, so a real
  /// offset leaves the band and is applied as before). The estimate's own
  /// floor: on images without an offset it settles on structure-dependent
  /// disparity errors (-0.025 px on synthetic town), which biased the scale
  /// (src/motion_solver/disparity_offset_prior.h; not in the seeds).
  double disparity_offset_deadband = 0.0;

  /// "none" (Matthies B.11: Sigma_M = H^-1 from the input covariances) or
  /// "residual": Sigma_M times the a posteriori variance factor
  /// max(1, cost / redundancy), so that errors the input covariances do not
  /// model (patch warp, aliasing, calibration) still show in Sigma_M when they
  /// show in the residuals (not in the seeds). "sandwich": that, and at
  /// least the cluster-robust covariance H^-1 (sum_i s_i s_i^T) H^-1 of the
  /// points' scores s_i in every direction (issue 16; src/geometry/
  /// robust_covariance.h): model error that is larger on some points than on
  /// others, or correlated within one point's observations, shows in it where
  /// a single variance factor averages it away.
  std::string covariance_scaling = "none";
  /// Calibration of the reported Sigma_M (issue 16; not in the seeds): with
  /// "residual" or "sandwich" the reported covariance uses the factor
  /// max(1, residual_factor_gain * cost / redundancy) instead of
  /// max(1, cost / redundancy); the fit's own covariance (the latter) stays
  /// what residual tests subtract (MotionEstimate::covariance_calibration),
  /// so the trajectory does not depend on the gain. Measured in
  /// docs/results.md "Session 16": the a posteriori factor of best's fits is
  /// mostly below 1 at 0-5 DN, so without a gain Sigma_M hardly grows with
  /// the noise.
  double residual_factor_gain = 1.0;  ///< [1, 10]
  /// The reported factor's floor: max(residual_factor_floor,
  /// residual_factor_gain * cost / redundancy) (issue 16, session 21; 1 =
  /// the input covariances are the reported covariance's floor). Below 1 the
  /// well-fitting frames of clean images report less than the input
  /// covariances say; the fit's own covariance keeps the floor of 1, so the
  /// trajectory does not depend on it either.
  double residual_factor_floor = 1.0;  ///< (0, 1]

  template <class V>
  void ForEachField(V& v) {
    v("residual", residual);
    v("covariance_scaling", covariance_scaling);
    v("residual_factor_gain", residual_factor_gain);
    v("residual_factor_floor", residual_factor_floor);
    v("max_iterations", max_iterations);
    v("convergence_threshold", convergence_threshold);
    v("translation_scale", translation_scale);
    v("min_points", min_points);
    v("initial_weighting", initial_weighting);
    v("max_rotation_sigma", max_rotation_sigma);
    v("max_translation_sigma", max_translation_sigma);
    v("estimate_disparity_offset", estimate_disparity_offset);
    v("disparity_offset_initial", disparity_offset_initial);
    v("disparity_offset_sigma", disparity_offset_sigma);
    v("disparity_offset_min_sigma", disparity_offset_min_sigma);
    v("disparity_offset_deadband", disparity_offset_deadband);
  }
  Status Validate() const {
    VO_VALIDATE(residual == "3d" || residual == "reprojection", "residual", residual);
    VO_VALIDATE(covariance_scaling == "none" || covariance_scaling == "residual" ||
                    covariance_scaling == "sandwich",
                "covariance_scaling", covariance_scaling);
    VO_RETURN_IF_ERROR(
        internal::ValidateResidualFactor(residual_factor_gain, residual_factor_floor));
    VO_VALIDATE(max_iterations >= 1, "max_iterations", max_iterations);
    VO_VALIDATE(convergence_threshold > 0.0, "convergence_threshold", convergence_threshold);
    VO_VALIDATE(translation_scale > 0.0, "translation_scale", translation_scale);
    VO_VALIDATE(min_points >= 3, "min_points", min_points);
    VO_VALIDATE(initial_weighting == "covariance" || initial_weighting == "yang" ||
                    initial_weighting == "uniform",
                "initial_weighting", initial_weighting);
    VO_VALIDATE(max_rotation_sigma >= 0.0, "max_rotation_sigma", max_rotation_sigma);
    VO_VALIDATE(max_translation_sigma >= 0.0, "max_translation_sigma", max_translation_sigma);
    VO_VALIDATE(!estimate_disparity_offset || residual == "reprojection",
                "estimate_disparity_offset (needs residual reprojection)",
                estimate_disparity_offset);
    return internal::ValidateDisparityOffsetPrior(disparity_offset_initial,
                                                  disparity_offset_sigma,
                                                  disparity_offset_min_sigma,
                                                  disparity_offset_deadband);
  }
};

/// The "ml" solver's own interface, returned by MakeMlSolver (as OpenCV's
/// ORB::create() returns Ptr<ORB>): a MotionSolver plus its disparity-offset
/// state (estimate_disparity_offset). One created by name from a config is
/// this type too.
class MlSolver : public MotionSolver {
 public:
  /// px, the latest estimate of delta (the latest frame's posterior mean).
  virtual double disparity_offset() const = 0;
  /// px, its standard deviation.
  virtual double disparity_offset_sigma() const = 0;
};

/// Registry name "ml".
StatusOr<std::unique_ptr<MlSolver>> MakeMlSolver(const MlOptions& options = {});

}  // namespace vo
