// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// "lm_cloud": Johansson's point-cloud fit (thesis 3.9): Levenberg-Marquardt on
// the motion between the previous and the current 3-D point clouds,
// parameterised by the Euler angles (phi, theta, psi) of eq. 3.20 and a
// translation t.
//
// Direction (consistent with T_prev_curr = [R t; 0 1], eq. 3.21):
//   residual "3d":           r_i = P_prev,i - (R P_curr,i + t)       (3 per point)
//   residual "reprojection": r_i = pi(R P_curr,i + t) - z_prev,i     (uL vL uR vR)
//   residual "symmetric_reprojection" (issue 12, not in the thesis): the above
//     and pi(R^T (P_prev,i - t)) - z_curr,i (8 per point): both frames'
//     pixels are compared with the other frame's moved point.
// so the estimate maps current points into the previous frame and the
// trajectory accumulates as M_current = M_previous M_update (eq. 3.22), i.e.
// T_world_curr = T_world_prev T_prev_curr.
//
// Eq. 3.20 (as printed, each factor a "passive" rotation):
//   R = Mz(psi) My(theta) Mx(phi),
//   Mz = [c s 0; -s c 0; 0 0 1], My = [c 0 -s; 0 1 0; s 0 c], Mx = [1 0 0; 0 c s; 0 -s c].
//
// Covariance: s^2 (J^T J)^-1 from the final (whitened) Jacobian over the free
// parameters, s^2 = cost / (m - k) the residual variance (m residuals, k free
// parameters), mapped from (Euler, t) to the types.h right perturbation. This
// is the classical least-squares covariance; it assumes the residuals are
// independent and equally (or correctly) weighted, which 3-D residuals of
// stereo points are not, so it is an approximation (docs/motion.md).
// With a fixed part (modes "translation"/"rotation") the fixed block is taken
// from problem.prior when it is valid; without a prior the fixed part is
// "unknown" and covariance_valid is false. covariance_valid is also false for
// a zero-residual fit (s^2 = 0).
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "vo/config.h"
#include "vo/motion_solver.h"
#include "vo/status.h"

namespace vo {

struct LmCloudOptions {
  /// "rotation_translation" (6 parameters), "translation" (rotation fixed to
  /// the prior's rotation when problem.prior is valid, else identity) or
  /// "rotation" (translation fixed to the prior's, else 0). Thesis 3.9/4.3.
  std::string mode = "rotation_translation";
  /// "none" (Johansson's unweighted fit) or "expected_error": 3-D residuals
  /// weighted by 1 / (eps_prev^2 + eps_curr^2) with eps the expected depth error
  /// of eq. 4.2 / eq. 3.9, eps = Z^2 / (f b) * sigma_disparity, sigma_disparity^2
  /// = var(uL) + var(uR) from the pixel covariances; reprojection residuals
  /// whitened by the 2x2 pixel covariances. "expected_error_ray": the same
  /// eps, but as an error ALONG each point's viewing ray (eq. 3.8 is a depth
  /// error) with the pixel error times Z / f across it, i.e. the 3-D residual
  /// whitened by the sum of the two points' 3x3 covariances; with the
  /// reprojection residual (issue 12, not in the thesis) the current point's
  /// 3x3 covariance is carried through the motion and the projection and added
  /// to the previous pixels' (effective variance; set at the pixel-weighted
  /// solution, then solved again).
  std::string weighting = "none";
  /// "3d", "reprojection" or "symmetric_reprojection" (see above).
  std::string residual = "3d";
  int max_iterations = 100;        ///< LM iterations, >= 1
  double initial_lambda = 1e-3;    ///< LM damping start (relative to diag), > 0
  /// Converged when the parameter step is below this (rad / m, relative to
  /// 1 + |p|). > 0.
  double step_tolerance = 1e-12;
  int min_points = 3;              ///< >= 1 (translation mode needs 1, others 3)
  /// Fail when the covariance (when valid) gives a rotation / translation
  /// standard deviation above these (rad / m): motion not observable, e.g. all
  /// points at 1 km. 0 disables. >= 0.
  /// expected_error_ray only: a fit needs at least min_points correspondences
  /// whose expected depth error is at most this fraction of their depth in both
  /// frames; else it fails as "not observable (all points far)". The ray
  /// weighting trusts far points across their rays, and for points with
  /// (nearly) unknown depth the linearised covariance is then far too small
  /// (all points at 1 km, 1 m forward: 0.77 m error claimed as 0.06 m). > 0.
  double max_relative_depth_error = 0.5;
  double max_rotation_sigma = 0.1;
  double max_translation_sigma = 1.0;
  /// "residual" (the classical s^2 (J^T J)^-1 above) or "sandwich" (issue 16,
  /// not in the thesis; rotation_translation mode only, else "residual"): at
  /// least that and at least the cluster-robust covariance (J^T J)^-1
  /// (sum_i g_i g_i^T) (J^T J)^-1 of the points' gradients g_i = J_i^T r_i in
  /// every direction (src/geometry/robust_covariance.h), so that model error
  /// concentrated on some points, or larger than the weights say on
  /// influential ones, shows in the covariance.
  std::string covariance_scaling = "residual";
  /// Online self-calibration of a constant disparity offset delta (px), as
  /// ml's (ml.h estimate_disparity_offset: measured uR = ideal uR + delta, a
  /// Gaussian prior replaced by each frame's posterior). Not in the thesis
  /// (issue 12); a reprojection residual and mode "rotation_translation" only.
  /// delta is a 7th LM parameter: the current points are re-triangulated with
  /// the corrected disparity (scaled along their rays by d / (d + delta)) and
  /// the predicted right columns carry delta. Reset() restarts from the prior.
  bool estimate_disparity_offset = false;
  double disparity_offset_initial = 0.0;     ///< px, prior mean at start/Reset, finite
  double disparity_offset_sigma = 0.5;       ///< px, prior sigma at start/Reset, > 0
  double disparity_offset_min_sigma = 0.02;  ///< px, floor of the running sigma, > 0
  /// px, >= 0 (0 = off): as ml.h disparity_offset_deadband.
  double disparity_offset_deadband = 0.0;

  template <class V>
  void ForEachField(V& v) {
    v("mode", mode);
    v("weighting", weighting);
    v("residual", residual);
    v("max_iterations", max_iterations);
    v("initial_lambda", initial_lambda);
    v("step_tolerance", step_tolerance);
    v("min_points", min_points);
    v("max_relative_depth_error", max_relative_depth_error);
    v("max_rotation_sigma", max_rotation_sigma);
    v("max_translation_sigma", max_translation_sigma);
    v("covariance_scaling", covariance_scaling);
    v("estimate_disparity_offset", estimate_disparity_offset);
    v("disparity_offset_initial", disparity_offset_initial);
    v("disparity_offset_sigma", disparity_offset_sigma);
    v("disparity_offset_min_sigma", disparity_offset_min_sigma);
    v("disparity_offset_deadband", disparity_offset_deadband);
  }
  Status Validate() const {
    VO_VALIDATE(mode == "rotation_translation" || mode == "translation" || mode == "rotation",
                "mode", mode);
    VO_VALIDATE(weighting == "none" || weighting == "expected_error" ||
                    weighting == "expected_error_ray",
                "weighting", weighting);
    VO_VALIDATE(residual == "3d" || residual == "reprojection" ||
                    residual == "symmetric_reprojection",
                "residual", residual);
    VO_VALIDATE(max_iterations >= 1, "max_iterations", max_iterations);
    VO_VALIDATE(initial_lambda > 0.0, "initial_lambda", initial_lambda);
    VO_VALIDATE(step_tolerance > 0.0, "step_tolerance", step_tolerance);
    VO_VALIDATE(min_points >= 1, "min_points", min_points);
    VO_VALIDATE(max_relative_depth_error > 0.0, "max_relative_depth_error",
                max_relative_depth_error);
    VO_VALIDATE(max_rotation_sigma >= 0.0, "max_rotation_sigma", max_rotation_sigma);
    VO_VALIDATE(max_translation_sigma >= 0.0, "max_translation_sigma", max_translation_sigma);
    VO_VALIDATE(covariance_scaling == "residual" || covariance_scaling == "sandwich",
                "covariance_scaling", covariance_scaling);
    VO_VALIDATE(!estimate_disparity_offset ||
                    (residual != "3d" && mode == "rotation_translation"),
                "estimate_disparity_offset (needs a reprojection residual, mode "
                "rotation_translation)",
                estimate_disparity_offset);
    return internal::ValidateDisparityOffsetPrior(disparity_offset_initial,
                                                  disparity_offset_sigma,
                                                  disparity_offset_min_sigma,
                                                  disparity_offset_deadband);
  }
};

/// The "lm_cloud" solver's own interface, returned by MakeLmCloudSolver (as
/// MlSolver): a MotionSolver plus its disparity-offset state
/// (estimate_disparity_offset; the prior's mean and sigma when off).
class LmCloudSolver : public MotionSolver {
 public:
  /// px, the latest estimate of delta (the latest frame's posterior mean).
  virtual double disparity_offset() const = 0;
  /// px, its standard deviation.
  virtual double disparity_offset_sigma() const = 0;
};

/// Registry name "lm_cloud".
StatusOr<std::unique_ptr<LmCloudSolver>> MakeLmCloudSolver(const LmCloudOptions& options = {});

/// Johansson eq. 3.20: R(phi, theta, psi) = Mz(psi) My(theta) Mx(phi).
Eigen::Matrix3d EulerRotation(const Eigen::Vector3d& phi_theta_psi);
/// Inverse of EulerRotation (theta in [-pi/2, pi/2]); exact away from
/// |theta| = pi/2.
Eigen::Vector3d EulerAngles(const Eigen::Matrix3d& R);

}  // namespace vo
