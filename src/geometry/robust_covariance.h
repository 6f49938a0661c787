// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The cluster-robust ("sandwich") covariance of a least-squares estimate
// (issue 16; not in the seeds). A solver's classical covariance H^-1 (times
// the a posteriori variance factor) holds only when every residual has the
// variance its weight says and residuals of different points are
// independent. Model errors that a feature's own pixel covariance does not
// know (patch warp, aliasing, blur, a mismatch that survived the rejectors)
// are larger on some points than on others and often correlated within one
// point's observations (the same template in both frames). The sandwich
//   Sigma = H^-1 (sum_i s_i s_i^T) H^-1 * n / (n - K),
// with s_i = J_i^T W_i r_i the gradient contribution ("score") of the i-th
// independent cluster of residuals (here: one point's) at the solution,
// estimates the estimate's covariance from how the residuals actually scatter
// (Huber 1967, White 1980; n / (n - K) is the usual small-sample factor).
// With correct weights E[s_i s_i^T] = J_i^T W_i J_i, so it equals H^-1 on
// average; where the weights are wrong it follows the real error.
#pragma once

#include <algorithm>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace vo {
namespace internal {

/// Accumulates the scores of independent clusters (the "meat").
template <int K>
class SandwichMeat {
 public:
  using Vector = Eigen::Matrix<double, K, 1>;
  using Matrix = Eigen::Matrix<double, K, K>;
  void Add(const Vector& score) {
    meat_.noalias() += score * score.transpose();
    ++clusters_;
  }
  /// A term whose scatter is modelled, not observed (e.g. a prior): its
  /// information is added as the meat's expectation; not counted as a cluster.
  void AddExpected(const Matrix& information) { meat_ += information; }
  const Matrix& meat() const { return meat_; }
  int clusters() const { return clusters_; }

 private:
  Matrix meat_ = Matrix::Zero();
  int clusters_ = 0;
};

/// bread^-1 meat bread^-1 * n / (n - K); false when bread is not positive
/// definite or there are no more clusters than parameters.
template <int K>
bool SandwichCovariance(const Eigen::Matrix<double, K, K>& bread, const SandwichMeat<K>& meat,
                        Eigen::Matrix<double, K, K>* covariance) {
  const int n = meat.clusters();
  if (n <= K) return false;
  Eigen::LLT<Eigen::Matrix<double, K, K>> llt(bread);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, K, K> inv = llt.solve(Eigen::Matrix<double, K, K>::Identity());
  Eigen::Matrix<double, K, K> c = inv * meat.meat() * inv * (static_cast<double>(n) / (n - K));
  *covariance = 0.5 * (c + c.transpose());
  return covariance->allFinite();
}

/// The smallest covariance that is at least `floor` and at least `other` in
/// the directions where each is larger: in the frame where floor = I, the
/// eigenvalues of `other` below 1 are raised to 1 (so the result - floor and
/// the result - other are both positive semidefinite). Returns `floor` when
/// it is not positive definite or `other` is not finite.
template <class Mat>
Mat UpperEnvelope(const Mat& floor, const Mat& other) {
  Eigen::LLT<Mat> llt(floor);
  if (llt.info() != Eigen::Success || !other.allFinite()) return floor;
  const Mat L = llt.matrixL();
  // W = L^-1 other L^-T.
  const Mat Li_other = llt.matrixL().solve(other);
  const Mat W = llt.matrixL().solve(Li_other.transpose());
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (W + W.transpose()));
  if (es.info() != Eigen::Success) return floor;
  const auto lambda = es.eigenvalues().cwiseMax(1.0);
  const Mat V = L * es.eigenvectors();
  Mat out = V * lambda.asDiagonal() * V.transpose();
  return 0.5 * (out + out.transpose());
}

}  // namespace internal
}  // namespace vo
