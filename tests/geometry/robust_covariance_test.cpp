// vo-test-libs: vo_core
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The sandwich covariance and its upper envelope (src/geometry/
// robust_covariance.h) on weighted linear least squares, where the truth is
// known exactly: y_i = a_i^T x + e_i, 3 parameters.
#include "geometry/robust_covariance.h"

#include <gtest/gtest.h>

#include <iostream>
#include <random>

namespace vo {
namespace internal {
namespace {

using Matrix3 = Eigen::Matrix3d;
using Vector3 = Eigen::Vector3d;

struct Fit {
  Vector3 error;        // estimate - truth
  Matrix3 classical;    // (A^T W A)^-1 with the claimed weights
  Matrix3 sandwich;
};

// One regression of n points whose claimed sigma is 1; the true sigma is
// `near_sigma` for the points with |a| above the median (the influential
// ones) and 1 for the others.
Fit OneFit(int n, double near_sigma, std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Vector3> a(n);
  std::vector<double> y(n);
  for (int i = 0; i < n; ++i) {
    const double scale = i % 2 == 0 ? 3.0 : 0.5;  // half influential
    a[i] = Vector3(g(*rng), g(*rng), g(*rng)) * scale;
    const double sigma = i % 2 == 0 ? near_sigma : 1.0;
    y[i] = sigma * g(*rng);  // truth x = 0
  }
  Matrix3 H = Matrix3::Zero();
  Vector3 b = Vector3::Zero();
  for (int i = 0; i < n; ++i) {
    H += a[i] * a[i].transpose();
    b += a[i] * y[i];
  }
  Fit f;
  f.classical = H.inverse();
  f.error = f.classical * b;
  SandwichMeat<3> meat;
  for (int i = 0; i < n; ++i) meat.Add(a[i] * (y[i] - a[i].dot(f.error)));
  EXPECT_TRUE(SandwichCovariance<3>(H, meat, &f.sandwich));
  return f;
}

double MeanNees(double near_sigma, bool sandwich, int trials) {
  std::mt19937 rng(7);
  double sum = 0.0;
  for (int t = 0; t < trials; ++t) {
    const Fit f = OneFit(200, near_sigma, &rng);
    const Matrix3 c = sandwich ? UpperEnvelope<Matrix3>(f.classical, f.sandwich) : f.classical;
    sum += f.error.dot(c.ldlt().solve(f.error));
  }
  return sum / trials;
}

// Correct weights: the sandwich agrees with the classical covariance on
// average, and the envelope (never below the classical) stays near the chi^2_3
// mean of 3: it costs little calibration where the model is right.
TEST(RobustCovariance, MatchesTheClassicalCovarianceWhenTheWeightsAreRight) {
  std::mt19937 rng(3);
  Matrix3 ratio = Matrix3::Zero();
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    const Fit f = OneFit(200, 1.0, &rng);
    ratio += f.classical.inverse() * f.sandwich / trials;
  }
  EXPECT_LT((ratio - Matrix3::Identity()).cwiseAbs().maxCoeff(), 0.05) << ratio;
  const double nees = MeanNees(1.0, true, trials);
  std::cout << "[robust_covariance] right weights: envelope mean NEES " << nees << "\n";
  EXPECT_GT(nees, 2.3);  // the envelope is conservative by a little
  EXPECT_LT(nees, 3.2);
}

// The influential half's noise is 3x what its weights say: the classical
// covariance is ~9x too small where those points decide (NEES far above 3);
// the sandwich follows the real scatter.
TEST(RobustCovariance, CoversHeteroscedasticModelError) {
  const double classical = MeanNees(3.0, false, 400);
  const double robust = MeanNees(3.0, true, 400);
  std::cout << "[robust_covariance] 3x noise on the influential half: mean NEES classical "
            << classical << ", envelope " << robust << " (chi^2_3: 3)\n";
  EXPECT_GT(classical, 15.0);
  EXPECT_GT(robust, 2.4);
  EXPECT_LT(robust, 3.6);
}

TEST(RobustCovariance, UpperEnvelopeBoundsBothAndKeepsTheLarger) {
  Matrix3 a = Matrix3::Identity();
  Matrix3 b = Vector3(4.0, 0.25, 1.0).asDiagonal();
  const Matrix3 u = UpperEnvelope<Matrix3>(a, b);
  EXPECT_LT((u - Matrix3(Vector3(4.0, 1.0, 1.0).asDiagonal())).norm(), 1e-12);
  // Correlated inputs: both differences positive semidefinite.
  Eigen::Matrix3d L;
  L << 2, 0, 0, 0.5, 1, 0, -0.3, 0.2, 0.7;
  a = L * L.transpose();
  b << 1, 0.9, 0, 0.9, 4, 0.1, 0, 0.1, 0.3;
  const Matrix3 v = UpperEnvelope<Matrix3>(a, b);
  for (const Matrix3& d : {Matrix3(v - a), Matrix3(v - b)}) {
    Eigen::SelfAdjointEigenSolver<Matrix3> es(d);
    EXPECT_GT(es.eigenvalues().minCoeff(), -1e-9) << d;
  }
  // b below a: a itself; a not positive definite: a returned unchanged.
  EXPECT_LT((UpperEnvelope<Matrix3>(a, 0.5 * a) - a).norm(), 1e-9);
  const Matrix3 singular = Vector3(1.0, 0.0, 1.0).asDiagonal();
  EXPECT_EQ(UpperEnvelope<Matrix3>(singular, b), singular);
}

TEST(RobustCovariance, RefusesTooFewClustersAndASingularBread) {
  SandwichMeat<3> meat;
  for (int i = 0; i < 3; ++i) meat.Add(Vector3::Ones());
  Matrix3 c;
  EXPECT_FALSE(SandwichCovariance<3>(Matrix3::Identity(), meat, &c));  // n = K
  meat.Add(Vector3::UnitX());
  EXPECT_TRUE(SandwichCovariance<3>(Matrix3::Identity(), meat, &c));
  EXPECT_FALSE(SandwichCovariance<3>(Matrix3::Zero(), meat, &c));
}

}  // namespace
}  // namespace internal
}  // namespace vo
