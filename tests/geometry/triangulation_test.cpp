// vo-test-libs: vo_core vo_geometry_triangulation vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/geometry/triangulation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "geometry/ray_approach.h"

#include "support/cameras.h"

#include "vo/geometry/so3.h"

namespace vo {
namespace {

StereoCamera Kitti() { return testing::Kitti06Camera(); }

Eigen::Vector2d Project(const Eigen::Matrix<double, 3, 4>& P, const Eigen::Vector3d& X) {
  const Eigen::Vector3d h = P * X.homogeneous();
  return h.head<2>() / h.z();
}

// A general (non-rectified) second view: rotated and translated.
Eigen::Matrix<double, 3, 4> GeneralP2(const Eigen::Matrix3d& K) {
  Eigen::Matrix<double, 3, 4> Rt;
  Rt.leftCols<3>() = ExpSO3(Eigen::Vector3d(0.05, -0.1, 0.02));
  Rt.col(3) = Eigen::Vector3d(-0.4, 0.05, 0.1);
  return K * Rt;
}

Eigen::Matrix3d FundamentalFromP(const Eigen::Matrix<double, 3, 4>& P1,
                                 const Eigen::Matrix<double, 3, 4>& P2) {
  const Eigen::Vector3d e2 = P2.col(3) - P2.leftCols<3>() * P1.leftCols<3>().inverse() * P1.col(3);
  const Eigen::Matrix<double, 4, 3> P1p = P1.transpose() * (P1 * P1.transpose()).inverse();
  return Skew(e2) * P2 * P1p;
}

TEST(Triangulation, DltIsExactWithoutNoise) {
  const StereoCamera cam = Kitti();
  const auto Pl = cam.ProjectionLeft(), Pr = cam.ProjectionRight();
  for (const Eigen::Vector3d& X : {Eigen::Vector3d(1, 0.5, 5), Eigen::Vector3d(-8, 1.5, 40),
                                  Eigen::Vector3d(0.2, -2, 2)}) {
    Eigen::Vector3d Y;
    ASSERT_TRUE(TriangulateDLT(Pl, Pr, Project(Pl, X), Project(Pr, X), &Y));
    EXPECT_LT((X - Y).norm(), 1e-9 * X.norm());
    ASSERT_TRUE(TriangulateMidpoint(Pl, Pr, Project(Pl, X), Project(Pr, X), &Y));
    EXPECT_LT((X - Y).norm(), 1e-9 * X.norm());
  }
}

TEST(Triangulation, KanataniSatisfiesEpipolarConstraintAndBeatsMidpoint) {
  const StereoCamera cam = Kitti();
  const auto P1 = cam.ProjectionLeft();
  const auto P2 = GeneralP2(cam.K());
  const Eigen::Matrix3d F = FundamentalFromP(P1, P2);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);  // test-only, any libstdc++ is fine
  std::uniform_real_distribution<double> ux(-6, 6), uy(-2, 2), uz(4, 30);
  std::vector<double> err_opt, err_mid;
  double repr_opt = 0.0, repr_raw = 0.0;
  int n = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d X(ux(rng), uy(rng), uz(rng));
    const Eigen::Vector2d t1 = Project(P1, X), t2 = Project(P2, X);
    const Eigen::Vector2d x1 = t1 + Eigen::Vector2d(noise(rng), noise(rng));
    const Eigen::Vector2d x2 = t2 + Eigen::Vector2d(noise(rng), noise(rng));
    const OptimalCorrectionResult c = KanataniCorrection(F, x1, x2);
    ASSERT_TRUE(c.converged);
    // Thesis 2.4: |x'^T F x| < 1e-6 counts as fulfilled. Normalise F's scale.
    EXPECT_LT(c.residual / F.norm(), 1e-9);
    EXPECT_LT(EpipolarDistance(F, c.x1, c.x2), 1e-6);
    EXPECT_LE(c.correction_px2, (x1 - t1).squaredNorm() + (x2 - t2).squaredNorm() + 1e-9)
        << "the optimum is no farther than the true points";
    Eigen::Vector3d Xo, Xm;
    ASSERT_TRUE(TriangulateDLT(P1, P2, c.x1, c.x2, &Xo));
    ASSERT_TRUE(TriangulateMidpoint(P1, P2, x1, x2, &Xm));
    err_opt.push_back((Xo - X).norm());
    err_mid.push_back((Xm - X).norm());
    repr_opt += (Project(P1, Xo) - x1).squaredNorm() + (Project(P2, Xo) - x2).squaredNorm();
    repr_raw += (Project(P1, Xm) - x1).squaredNorm() + (Project(P2, Xm) - x2).squaredNorm();
    ++n;
  }
  // The optimally corrected reconstruction has the smallest reprojection error
  // of all points (it is the ML estimate) and a smaller typical 3-D error.
  EXPECT_LT(repr_opt, repr_raw);
  std::sort(err_opt.begin(), err_opt.end());
  std::sort(err_mid.begin(), err_mid.end());
  const double med_opt = err_opt[n / 2], med_mid = err_mid[n / 2];
  std::printf("median 3-D error: optimal %.4f m, midpoint %.4f m; mean sq reprojection "
              "optimal %.4f, midpoint %.4f px^2\n",
              med_opt, med_mid, repr_opt / n, repr_raw / n);
  EXPECT_LT(med_opt, med_mid);
}

// The inhomogeneous solve is the DLT's point for every corrected pair (the
// rays meet) at 1-100 m (the presets' depth range), in the rectified rig and
// in a general second view; degenerate input is refused.
TEST(Triangulation, InhomogeneousEqualsDltOnCorrectedPairs) {
  const StereoCamera cam = Kitti();
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.7);
  std::uniform_real_distribution<double> ux(-1, 1), uz(1.0, 100.0);
  double worst = 0.0;
  for (const bool rectified : {true, false}) {
    const auto P1 = cam.ProjectionLeft();
    const auto P2 = rectified ? cam.ProjectionRight() : GeneralP2(cam.K());
    const Eigen::Matrix3d F = rectified ? cam.FundamentalLeftRight() : FundamentalFromP(P1, P2);
    for (int i = 0; i < 2000; ++i) {
      const double z = uz(rng);
      const Eigen::Vector3d X(ux(rng) * 0.7 * z, ux(rng) * 0.25 * z, z);
      const Eigen::Vector2d x1 = Project(P1, X) + Eigen::Vector2d(noise(rng), noise(rng));
      const Eigen::Vector2d x2 = Project(P2, X) + Eigen::Vector2d(noise(rng), noise(rng));
      const OptimalCorrectionResult c = KanataniCorrection(F, x1, x2);
      ASSERT_TRUE(c.converged);
      Eigen::Vector3d a, b;
      const bool ok_a = TriangulateDLT(P1, P2, c.x1, c.x2, &a);
      const bool ok_b = TriangulateDLTInhomogeneous(P1, P2, c.x1, c.x2, &b);
      ASSERT_EQ(ok_a, ok_b) << "point " << i;
      if (!ok_a) continue;
      worst = std::max(worst, (a - b).norm() / a.norm());
    }
    std::printf("%s: worst relative difference inhomogeneous vs svd %.3g\n",
                rectified ? "rectified" : "general", worst);
    EXPECT_LT(worst, rectified ? 1e-10 : 1e-6);
    worst = 0.0;
  }
  // Parallel rays (zero disparity) and non-finite input: false, X untouched.
  const auto Pl = cam.ProjectionLeft(), Pr = cam.ProjectionRight();
  Eigen::Vector3d X(7, 7, 7);
  EXPECT_FALSE(TriangulateDLTInhomogeneous(Pl, Pr, {300.0, 100.0}, {300.0, 100.0}, &X));
  EXPECT_FALSE(TriangulateDLTInhomogeneous(Pl, Pr, {NAN, 100.0}, {290.0, 100.0}, &X));
  EXPECT_FALSE(TriangulateDLTInhomogeneous(Pl, Pr, {INFINITY, 100.0}, {290.0, 100.0}, &X));
  // Nearly parallel: 1e-6 px of disparity (~4e8 m). The SVD still answers.
  EXPECT_FALSE(TriangulateDLTInhomogeneous(Pl, Pr, {300.0, 100.0}, {300.0 - 1e-6, 100.0}, &X));
  EXPECT_EQ(X, Eigen::Vector3d(7, 7, 7));
  Eigen::Vector3d far;
  EXPECT_TRUE(TriangulateDLT(Pl, Pr, {300.0, 100.0}, {300.0 - 1e-6, 100.0}, &far));
}

TEST(Triangulation, RectifiedCorrectionAveragesRows) {
  const StereoCamera cam = Kitti();
  const Eigen::Matrix3d F = cam.FundamentalLeftRight();
  const OptimalCorrectionResult c =
      KanataniCorrection(F, Eigen::Vector2d(500, 100.8), Eigen::Vector2d(470, 100.2));
  ASSERT_TRUE(c.converged);
  EXPECT_NEAR(c.x1.y(), 100.5, 1e-9);
  EXPECT_NEAR(c.x2.y(), 100.5, 1e-9);
  EXPECT_NEAR(c.x1.x(), 500, 1e-9);
  EXPECT_NEAR(c.correction_px2, 0.18, 1e-9);
}

TEST(Triangulation, ExpectedErrorAndCovariance) {
  // Thesis example: f = 1000 px, b = 0.06 m, Z = 2 m -> d = 30 px; 1 px total
  // correction gives ~6.7 cm ("2 meters away ... 6 cm").
  EXPECT_NEAR(ExpectedGeometricError(1000, 0.06, 30, 0.5, 0.5), 0.0667, 1e-3);
  EXPECT_TRUE(std::isinf(ExpectedGeometricError(1000, 0.06, 0, 0.5, 0.5)));
  const StereoCamera cam = Kitti();
  Eigen::Matrix3d S;
  const Eigen::Vector3d X(1, 0.5, 20);
  ASSERT_TRUE(RectifiedTriangulationCovariance(cam, cam.ProjectLeft(X), cam.ProjectRight(X),
                                               0.5, &S));
  // sigma_Z = Z^2 / (f b) * sqrt(2) sigma.
  const double sz = X.z() * X.z() / (cam.fx * cam.baseline) * std::sqrt(2.0) * 0.5;
  EXPECT_NEAR(std::sqrt(S(2, 2)), sz, 1e-9);
  EXPECT_GT(S.determinant(), 0.0);
  // Monte-Carlo check of the full Jacobian.
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.5);
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  const int N = 20000;
  for (int i = 0; i < N; ++i) {
    Eigen::Vector2d l = cam.ProjectLeft(X) + Eigen::Vector2d(n(rng), n(rng));
    Eigen::Vector2d r = cam.ProjectRight(X) + Eigen::Vector2d(n(rng), n(rng));
    const double d = l.x() - r.x();
    const Eigen::Vector3d Y((l.x() - cam.cx) * cam.baseline / d,
                            (0.5 * (l.y() + r.y()) - cam.cy) * cam.baseline / d,
                            cam.fx * cam.baseline / d);
    M += (Y - X) * (Y - X).transpose();
  }
  M /= N;
  EXPECT_NEAR(M(0, 0), S(0, 0), 0.1 * S(0, 0));
  EXPECT_NEAR(M(2, 2), S(2, 2), 0.1 * S(2, 2));
}

// The one closest-approach routine (src/geometry/ray_approach.h) behind the
// JPL correlator's ray intersection and TriangulateMidpoint.
TEST(RayApproach, ClosestApproachIncludingParallelRays) {
  // Skew rays: x axis and a line parallel to y at z = 1.
  internal::RayApproach a = internal::ClosestApproach({0, 0, 0}, {1, 0, 0}, {2, -3, 1}, {0, 1, 0});
  EXPECT_FALSE(a.parallel);
  EXPECT_NEAR((a.p1 - Eigen::Vector3d(2, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((a.p2 - Eigen::Vector3d(2, 0, 1)).norm(), 0, 1e-12);
  // Parallel rays: the foot of c1 on ray 2 (the slide's dotp == 0 bug case).
  a = internal::ClosestApproach({0, 0, 0}, {0, 0, 1}, {0.5, 0, 4}, {0, 0, 2});
  EXPECT_TRUE(a.parallel);
  EXPECT_NEAR((a.p1 - Eigen::Vector3d(0, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((a.p2 - Eigen::Vector3d(0.5, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((a.p1 - a.p2).norm(), 0.5, 1e-12);
}

}  // namespace
}  // namespace vo
