// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Two-view triangulation (Johansson 3.8): Kanatani's optimal correction of a
// correspondence onto the epipolar constraint (3.8.1, eq. 3.17), linear (DLT,
// SVD) reconstruction (3.8.2, eqs. 3.18-3.19), the midpoint method for
// comparison, and the expected geometric error of eq. 4.2.
//
// Epipolar convention everywhere: x2^T F x1 = 0 with x1 in the first view
// (e.g. the left image, F = StereoCamera::FundamentalLeftRight()) and x2 in the
// second. Points are pixels (types.h convention), homogeneous w = 1.
#pragma once

#include <Eigen/Core>

#include "vo/camera.h"

namespace vo {

struct OptimalCorrectionOptions {
  int max_iterations = 10;      ///< >= 1; converges in 2-4 in practice
  double tolerance_px2 = 1e-12; ///< stop when the total squared correction changes less (px^2)
};

struct OptimalCorrectionResult {
  Eigen::Vector2d x1 = Eigen::Vector2d::Zero();  ///< corrected first-view point (px)
  Eigen::Vector2d x2 = Eigen::Vector2d::Zero();  ///< corrected second-view point (px)
  double correction_px2 = 0.0;  ///< eq. 3.17: |x1 - x1_hat|^2 + |x2 - x2_hat|^2
  double residual = 0.0;        ///< |x2_hat^T F x1_hat| after correction (algebraic)
  int iterations = 0;
  bool converged = false;       ///< false: non-finite or no convergence
};

/// Kanatani's optimal correction (Kanatani, Sugaya & Niitsuma 2008, as used in
/// Johansson 3.8.1): iteratively moves (x1, x2) minimally (eq. 3.17) so that
/// x2^T F x1 = 0 holds exactly. Each step solves the constraint linearised at
/// the current estimate for the minimum-norm correction of the ORIGINAL
/// measurements, so the fixed point is the true minimiser of eq. 3.17 (same as
/// Hartley-Sturm, without its epipole singularity).
OptimalCorrectionResult KanataniCorrection(const Eigen::Matrix3d& F, const Eigen::Vector2d& x1,
                                           const Eigen::Vector2d& x2,
                                           const OptimalCorrectionOptions& options = {});

/// Distance (px) of x2 to the epipolar line F x1 in the second image.
double EpipolarDistance(const Eigen::Matrix3d& F, const Eigen::Vector2d& x1,
                        const Eigen::Vector2d& x2);

/// Linear triangulation (eq. 3.19): A X = 0 with the rows of [x]x P of both
/// views (two independent rows each), each row scaled to unit norm for
/// conditioning, solved by SVD (X = last right singular vector). Returns false
/// for a point at infinity (|w| tiny) or non-finite input.
bool TriangulateDLT(const Eigen::Matrix<double, 3, 4>& P1, const Eigen::Matrix<double, 3, 4>& P2,
                    const Eigen::Vector2d& x1, const Eigen::Vector2d& x2, Eigen::Vector3d* X);

/// The same four unit rows solved with X = (x, y, z, 1) by least squares
/// (Hartley & Zisserman 12.2, the "inhomogeneous method"; 3x3 normal
/// equations). Not in the thesis: TriangulateDLT's point, to rounding, when
/// the two rays meet (x1, x2 on each other's epipolar lines, e.g. after
/// KanataniCorrection), at a fifteenth of its cost (docs/performance.md
/// "Session 14"). The normal equations square the conditioning, so the
/// difference grows with the square of the depth: 4e-11 relative at 100 m on
/// KITTI's rig (the presets' max_depth), ~4e-9 at 1 km. For rays that miss
/// each other the two minimise different algebraic errors. Returns false for
/// non-finite input, (nearly) parallel rays, which it refuses far earlier than
/// TriangulateDLT (on KITTI's rig below ~2e-4 px of disparity, ~2000 km; the
/// SVD answers out to ~1e12), and a point beyond 1e12 of the origin.
bool TriangulateDLTInhomogeneous(const Eigen::Matrix<double, 3, 4>& P1,
                                 const Eigen::Matrix<double, 3, 4>& P2, const Eigen::Vector2d& x1,
                                 const Eigen::Vector2d& x2, Eigen::Vector3d* X);

/// The midpoint method (Johansson fig. 3.6a): midpoint of the shortest segment
/// between the two back-projected rays. Returns false for parallel rays.
bool TriangulateMidpoint(const Eigen::Matrix<double, 3, 4>& P1,
                         const Eigen::Matrix<double, 3, 4>& P2, const Eigen::Vector2d& x1,
                         const Eigen::Vector2d& x2, Eigen::Vector3d* X);

/// Johansson eq. 4.2, the expected depth error of one reconstructed point, in
/// metres. The printed formula is garbled in the seed; we implement the
/// reading that reproduces his example (2 m -> ~6 cm) and follows from eq. 3.8:
///   eps = fx * b / d^2 * (s1 + s2)
/// i.e. dZ/dd (eq. 3.8 in pixel units) times the total disparity change that
/// the optimal correction applied: s1 = |x_l - x_l_hat|, s2 = |x_r - x_r_hat| (px),
/// d = the corrected disparity (px). Returns +inf for d <= 0.
double ExpectedGeometricError(double fx, double baseline, double disparity, double s1,
                              double s2);

/// Σ (m^2) of a rectified triangulation Z = fx b / d, X = (u_l - cx) Z / fx,
/// Y = (v - cy) Z / fy with v = (v_l + v_r) / 2, from independent pixel noise of
/// standard deviation sigma_px on u_l, v_l, u_r, v_r (first-order propagation
/// J diag(sigma^2) J^T). Returns false for disparity <= 0.
bool RectifiedTriangulationCovariance(const StereoCamera& camera, const Eigen::Vector2d& left,
                                      const Eigen::Vector2d& right, double sigma_px,
                                      Eigen::Matrix3d* covariance);

}  // namespace vo
