// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The 3-D solvers' shared internals (not public API; issue 13): the inlier
// point pairs of a MotionProblem, Schonemann's weighted absolute orientation
// (Matthies B.1, Doc 6.5 p.27), Matthies' normal equations for the 3-D
// residual (Doc 6.5 p.25, B.6-B.9) and the conversions of his perturbation
// and covariance (B.11) to the types.h convention. Implemented in
// schonemann.cpp; used by schonemann, ml and lm_cloud.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "vo/motion_solver.h"
#include "vo/types.h"

namespace vo {
namespace internal {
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
}  // namespace internal

/// The solvers' sources name it motion3d:: (vo::motion3d was its public home
/// before issue 13 moved it here).
namespace motion3d = internal::motion3d;

}  // namespace vo
