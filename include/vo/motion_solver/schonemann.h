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

namespace motion3d {

/// The inlier correspondences of a MotionProblem in Matthies' notation:
/// P = previous-frame point, Q = current-frame point, Q = R P + T.
struct PointPairs {
  std::vector<int> index;                 ///< correspondence index in the problem
  std::vector<Eigen::Vector3d> P, Q;      ///< metres
  std::vector<Eigen::Matrix3d> Sigma_P, Sigma_Q;  ///< m^2
  int size() const { return static_cast<int>(P.size()); }
};

/// Collects the inliers of `problem`. Returns false with `*reason` when a used
/// point or covariance is non-finite or a covariance is not symmetric positive
/// definite (bad input is a failed estimate, not a silently dropped point).
bool GatherPointPairs(const MotionProblem& problem, PointPairs* pairs, std::string* reason);

/// det of a symmetric positive definite 3x3 matrix via its Cholesky factor.
double SpdDeterminant(const Eigen::Matrix3d& S);

/// Checks that `points` span a plane: false with `*reason` when they are
/// (nearly) coincident or collinear (relative tolerance 1e-6 of their extent).
bool CheckNonDegenerate(const std::vector<Eigen::Vector3d>& points, const std::string& which,
                        std::string* reason);
/// GatherPointPairs, then at least `min_points` pairs (num_inliers is set
/// to the count) and non-degenerate previous and current point sets: the
/// common input check of the 3-D solvers. False with a reason otherwise.
bool GatherRigidPairs(const MotionProblem& problem, int min_points, PointPairs* pairs,
                      int* num_inliers, std::string* reason);

/// Weighted absolute orientation (Matthies B.1 as summarised on Doc 6.5 p.27):
/// minimises sum w_i |Q_i - R P_i - T|^2.
///   E = sum w Q P^T - (sum w Q)(sum w P)^T / sum w = U S V^T,
///   R = U diag(1, 1, det(U V^T)) V^T  (proper rotation, the det fix),
///   T = (sum w Q - R sum w P) / sum w.
/// Returns false with `*reason` for fewer than 3 points, non-positive/non-finite
/// weights or a degenerate (rank < 2) cross-covariance.
bool WeightedAbsoluteOrientation(const std::vector<Eigen::Vector3d>& P,
                                 const std::vector<Eigen::Vector3d>& Q,
                                 const std::vector<double>& w, Eigen::Matrix3d* R,
                                 Eigen::Vector3d* T, std::string* reason);

/// Matthies' Gauss-Newton normal equations for the 3-D residual
/// e_i = Q_i - R P_i - T with weight W_i = (Sigma_Q + R Sigma_P R^T)^-1
/// (Doc 6.5 p.25; thesis B.6-B.9, derived here because the thesis is not in the
/// seeds). With R = Exp(dtheta) R0 ~ (I + [dtheta]x) R0 and T = T0 + dT:
///   e(dtheta, dT) ~ e0 + [R0 P]x dtheta - dT, so J = [ [R0 P]x , -I ] (3x6),
///   H = sum J^T W J, g = sum J^T W e0, cost = sum e0^T W e0.
/// The GN step solves H [dtheta; dT] = -g. Returns false when a W is not
/// computable. `scores` (may be null) receives each pair's J^T W e0, whose
/// sum is g.
bool MatthiesNormalEquations(const PointPairs& pairs, const Eigen::Matrix3d& R,
                             const Eigen::Vector3d& T, Matrix6d* H, Vector6d* g,
                             double* cost, std::vector<Vector6d>* scores = nullptr);

/// The linear map from Matthies' perturbation [dtheta; dT] of T_curr_prev = (R, T)
/// (R_true = Exp(dtheta) R, T_true = T + dT) to the types.h perturbation
/// delta = [phi; rho] of T_prev_curr (T_prev_curr_true = T_prev_curr Exp(delta)).
/// Derivation: T_prev_curr = (R^T, -R^T T); R_true^T = R^T Exp(-dtheta) gives
/// phi = -dtheta; -R_true^T T_true ~ -R^T T - R^T dT + R^T [dtheta]x T and
/// T_prev_curr Exp(delta) has translation R^T rho - R^T T, so
/// rho = -dT - [T]x dtheta. Hence A = [[-I, 0], [-[T]x, -I]].
Matrix6d MatthiesToRightPerturbation(const Eigen::Vector3d& T_matthies);

/// Sigma_M = H^-1 (thesis B.11) converted with A: A H^-1 A^T. False when H is
/// not positive definite.
bool MatthiesCovarianceToRight(const Matrix6d& H, const Eigen::Vector3d& T_matthies,
                               Matrix6d* covariance);

/// False with `*reason` when the largest rotation (rad) or translation (m)
/// standard deviation of `covariance` exceeds the limits (0 = no limit).
bool CheckObservable(const Matrix6d& covariance, double max_rotation_sigma,
                     double max_translation_sigma, std::string* reason);

}  // namespace motion3d
}  // namespace vo
