// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Johansson 3.8: optimal correction (3.8.1) and SVD reconstruction (3.8.2).
#include "vo/geometry/triangulation.h"

#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <Eigen/SVD>

#include "geometry/ray_approach.h"

namespace vo {

OptimalCorrectionResult KanataniCorrection(const Eigen::Matrix3d& F, const Eigen::Vector2d& x1,
                                           const Eigen::Vector2d& x2,
                                           const OptimalCorrectionOptions& options) {
  // Notation of Kanatani et al. 2008: x_hat = x - x_tilde is the current
  // estimate, x_tilde the accumulated correction. With g(a, b) = b^T F a, the
  // update is the minimum-norm solution of
  //   grad g(x_hat) . x_tilde_new = g(x_hat) + grad g(x_hat) . x_tilde_old,
  // i.e. x_tilde_new = grad * (g + grad . x_tilde_old) / |grad|^2, where only
  // the first two (pixel) components of F^T x2_hat and F x1_hat enter (Pk).
  OptimalCorrectionResult r;
  Eigen::Vector2d t1 = Eigen::Vector2d::Zero(), t2 = Eigen::Vector2d::Zero();
  Eigen::Vector2d h1 = x1, h2 = x2;
  double e0 = std::numeric_limits<double>::infinity();
  const int max_it = std::max(1, options.max_iterations);
  for (int it = 0; it < max_it; ++it) {
    const Eigen::Vector3d a(h1.x(), h1.y(), 1.0), b(h2.x(), h2.y(), 1.0);
    const Eigen::Vector3d Fa = F * a;            // epipolar line in view 2
    const Eigen::Vector3d Ftb = F.transpose() * b;  // epipolar line in view 1
    const Eigen::Vector2d g1 = Ftb.head<2>();    // d g / d x1
    const Eigen::Vector2d g2 = Fa.head<2>();     // d g / d x2
    const double denom = g1.squaredNorm() + g2.squaredNorm();
    r.iterations = it + 1;
    if (!(denom > 0.0) || !std::isfinite(denom)) break;  // degenerate F or input
    const double g = b.dot(Fa);
    const double num = g + g1.dot(t1) + g2.dot(t2);
    t1 = g1 * (num / denom);
    t2 = g2 * (num / denom);
    h1 = x1 - t1;
    h2 = x2 - t2;
    const double e = t1.squaredNorm() + t2.squaredNorm();
    if (!std::isfinite(e)) break;
    if (std::abs(e - e0) < options.tolerance_px2) {
      r.converged = true;
      break;
    }
    e0 = e;
  }
  r.x1 = h1;
  r.x2 = h2;
  r.correction_px2 = t1.squaredNorm() + t2.squaredNorm();
  const Eigen::Vector3d a(h1.x(), h1.y(), 1.0), b(h2.x(), h2.y(), 1.0);
  r.residual = std::abs(b.dot(F * a));
  if (!h1.allFinite() || !h2.allFinite()) r.converged = false;
  return r;
}

double EpipolarDistance(const Eigen::Matrix3d& F, const Eigen::Vector2d& x1,
                        const Eigen::Vector2d& x2) {
  const Eigen::Vector3d l = F * Eigen::Vector3d(x1.x(), x1.y(), 1.0);
  const double n = l.head<2>().norm();
  if (!(n > 0.0)) return std::numeric_limits<double>::infinity();
  return std::abs(l.dot(Eigen::Vector3d(x2.x(), x2.y(), 1.0))) / n;
}

namespace {

// The rows of [x]x P of both views (eq. 3.19), each scaled to unit norm;
// false when a row is zero or not finite.
bool DltRows(const Eigen::Matrix<double, 3, 4>& P1, const Eigen::Matrix<double, 3, 4>& P2,
             const Eigen::Vector2d& x1, const Eigen::Vector2d& x2, Eigen::Matrix4d* A) {
  // [x]x P X = 0 (eq. 3.18-3.19); rows 1 and 2 of [x]x P are x P3 - P1 and y P3 - P2
  // up to sign; the third is a combination of them.
  A->row(0) = x1.x() * P1.row(2) - P1.row(0);
  A->row(1) = x1.y() * P1.row(2) - P1.row(1);
  A->row(2) = x2.x() * P2.row(2) - P2.row(0);
  A->row(3) = x2.y() * P2.row(2) - P2.row(1);
  for (int i = 0; i < 4; ++i) {
    const double n = A->row(i).norm();
    if (!(n > 0.0) || !std::isfinite(n)) return false;
    A->row(i) /= n;
  }
  return true;
}

}  // namespace

bool TriangulateDLT(const Eigen::Matrix<double, 3, 4>& P1, const Eigen::Matrix<double, 3, 4>& P2,
                    const Eigen::Vector2d& x1, const Eigen::Vector2d& x2, Eigen::Vector3d* X) {
  Eigen::Matrix4d A;
  if (!DltRows(P1, P2, x1, x2, &A)) return false;
  Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (!h.allFinite() || std::abs(h(3)) < 1e-12 * h.head<3>().norm()) return false;
  *X = h.head<3>() / h(3);
  return X->allFinite();
}

bool TriangulateDLTInhomogeneous(const Eigen::Matrix<double, 3, 4>& P1,
                                 const Eigen::Matrix<double, 3, 4>& P2, const Eigen::Vector2d& x1,
                                 const Eigen::Vector2d& x2, Eigen::Vector3d* X) {
  Eigen::Matrix4d A;
  if (!DltRows(P1, P2, x1, x2, &A)) return false;
  // A [X; 1] = 0 in the least-squares sense: M X = -a, M = A's first three
  // columns, a its last.
  const Eigen::Matrix<double, 4, 3> M = A.leftCols<3>();
  const Eigen::Matrix3d N = M.transpose() * M;
  const Eigen::Vector3d b = -(M.transpose() * A.col(3));
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(N);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-14 * N.trace())) {
    return false;
  }
  const Eigen::Vector3d Y = ldlt.solve(b);
  if (!Y.allFinite() || !(Y.norm() < 1e12)) return false;
  *X = Y;
  return true;
}

bool TriangulateMidpoint(const Eigen::Matrix<double, 3, 4>& P1,
                         const Eigen::Matrix<double, 3, 4>& P2, const Eigen::Vector2d& x1,
                         const Eigen::Vector2d& x2, Eigen::Vector3d* X) {
  // P = [M | p4]: centre C = -M^-1 p4, ray direction M^-1 x.
  const Eigen::Matrix3d M1 = P1.leftCols<3>(), M2 = P2.leftCols<3>();
  const Eigen::Matrix3d M1i = M1.inverse(), M2i = M2.inverse();
  if (!M1i.allFinite() || !M2i.allFinite()) return false;
  const Eigen::Vector3d c1 = -M1i * P1.col(3), c2 = -M2i * P2.col(3);
  const Eigen::Vector3d d1 = (M1i * Eigen::Vector3d(x1.x(), x1.y(), 1.0)).normalized();
  const Eigen::Vector3d d2 = (M2i * Eigen::Vector3d(x2.x(), x2.y(), 1.0)).normalized();
  const internal::RayApproach ra = internal::ClosestApproach(c1, d1, c2, d2);
  if (ra.parallel) return false;
  *X = 0.5 * (ra.p1 + ra.p2);
  return X->allFinite();
}

double ExpectedGeometricError(double fx, double baseline, double disparity, double s1,
                              double s2) {
  if (!(disparity > 0.0)) return std::numeric_limits<double>::infinity();
  return fx * baseline / (disparity * disparity) * (std::abs(s1) + std::abs(s2));
}

bool RectifiedTriangulationCovariance(const StereoCamera& c, const Eigen::Vector2d& l,
                                      const Eigen::Vector2d& r, double sigma_px,
                                      Eigen::Matrix3d* cov) {
  const double d = l.x() - r.x();
  if (!(d > 0.0)) return false;
  const double b = c.baseline;
  const double Z = c.fx * b / d;
  const double X = (l.x() - c.cx) * b / d;
  const double Y = (0.5 * (l.y() + r.y()) - c.cy) * (c.fx / c.fy) * b / d;
  // Partial derivatives w.r.t. (u_l, v_l, u_r, v_r); dd/du_l = 1, dd/du_r = -1.
  Eigen::Matrix<double, 3, 4> J;
  J.row(0) << b / d - X / d, 0.0, X / d, 0.0;
  J.row(1) << -Y / d, 0.5 * (c.fx / c.fy) * b / d, Y / d, 0.5 * (c.fx / c.fy) * b / d;
  J.row(2) << -Z / d, 0.0, Z / d, 0.0;
  *cov = (sigma_px * sigma_px) * J * J.transpose();
  return cov->allFinite();
}

namespace internal {

RayApproach ClosestApproach(const Eigen::Vector3d& c1, const Eigen::Vector3d& d1,
                            const Eigen::Vector3d& c2, const Eigen::Vector3d& d2) {
  RayApproach out;
  const Eigen::Vector3d w0 = c1 - c2;
  const double a = d1.dot(d1), b = d1.dot(d2), c = d2.dot(d2);
  const double d = d1.dot(w0), e = d2.dot(w0);
  const double den = a * c - b * b;
  if (!(den > 1e-14 * a * c) || c <= 0.0) {
    // Parallel (Doc 6.5 p.16: "if dotp == 0, m2 should be -dotbv2"): any point
    // of ray 1 works; take c1 and its foot on ray 2.
    out.parallel = true;
    out.s = 0.0;
    out.t = c > 0.0 ? e / c : 0.0;
  } else {
    out.s = (b * e - c * d) / den;
    out.t = (a * e - b * d) / den;
  }
  out.p1 = c1 + out.s * d1;
  out.p2 = c2 + out.t * d2;
  return out;
}

}  // namespace internal
}  // namespace vo
