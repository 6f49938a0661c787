// vo-test-libs: vo_outlier_rejector_epipolar_inliers
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// src/outlier_rejector/epipolar_inliers.h: every build decides each point as
// ransac_f's per-point Eigen form did (its byte-identical output depends on
// it), including points placed at the threshold's rounding edge.
#include "outlier_rejector/epipolar_inliers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace vo {
namespace internal {
namespace {

// The form ransac_f used before the kernels.
bool EigenForm(const Eigen::Matrix3d& F, const Eigen::Vector2d& xc, const Eigen::Vector2d& xp,
               double t) {
  const Eigen::Vector3d a(xc.x(), xc.y(), 1.0), b(xp.x(), xp.y(), 1.0);
  const Eigen::Vector3d lp = F * a, lc = F.transpose() * b;
  const double e = std::abs(b.dot(lp));
  return e <= t * lp.head<2>().norm() && e <= t * lc.head<2>().norm();
}

TEST(EpipolarInliers, EveryKernelDecidesAsTheEigenForm) {
  std::mt19937 rng(20261222);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> col(0.0, 1241.0), row(0.0, 376.0);
  const double t = 2.0;
  int inliers = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix3d F;
    for (int k = 0; k < 9; ++k) F.data()[k] = g(rng) * std::exp(2.0 * g(rng));
    const int n = 101;  // not a multiple of any vector width
    std::vector<Eigen::Vector2d> c(n), p(n);
    for (int i = 0; i < n; ++i) {
      c[i] = Eigen::Vector2d(col(rng), row(rng));
      // Previous positions on the current one's epipolar line, moved off it
      // by about t (so the decisions are not all one way, and some points sit
      // where rounding decides).
      const Eigen::Vector3d l = F * c[i].homogeneous();
      const double nl = l.head<2>().norm();
      if (!(nl > 0.0)) {
        p[i] = Eigen::Vector2d(col(rng), row(rng));
        continue;
      }
      const Eigen::Vector2d dir(-l.y() / nl, l.x() / nl), normal(l.x() / nl, l.y() / nl);
      const Eigen::Vector2d foot = -l.z() / nl * normal;
      const double off = t * (i % 3 == 0 ? 1.0 + 1e-15 * g(rng) : 1.0 + 0.5 * g(rng));
      p[i] = foot + 200.0 * g(rng) * dir + off * normal;
    }
    const EpipolarPoints pts(c, p);
    for (const std::string& kernel : EpipolarInlierKernels()) {
      std::vector<std::uint8_t> m(static_cast<std::size_t>(n), 7);
      ASSERT_TRUE(EpipolarInlierMaskWithKernel(kernel, F, pts, t, m.data()));
      for (int i = 0; i < n; ++i) {
        ASSERT_EQ(m[i], EigenForm(F, c[i], p[i], t) ? 1 : 0) << kernel << " trial " << trial
                                                           << " point " << i;
      }
    }
    std::vector<std::uint8_t> m(static_cast<std::size_t>(n));
    const int count = EpipolarInlierMask(F, pts, t, m.data());
    inliers += count;
    // The early-exit count: exact above `best`, at most `best` otherwise.
    EXPECT_EQ(EpipolarInlierCountAbove(F, pts, t, count - 1), count);
    EXPECT_LE(EpipolarInlierCountAbove(F, pts, t, count), count);
    EXPECT_LE(EpipolarInlierCountAbove(F, pts, t, n), n);
  }
  EXPECT_GT(inliers, 200);  // both outcomes occur (the second distance is not placed)
  EXPECT_LT(inliers, 200 * 101 - 200);
  EXPECT_EQ(EpipolarInlierKernels().back(), "portable");
  EXPECT_FALSE(EpipolarInlierMaskWithKernel("no_such_kernel", Eigen::Matrix3d::Identity(),
                                            EpipolarPoints({}, {}), 2.0, nullptr));
}

}  // namespace
}  // namespace internal
}  // namespace vo
