// vo-test-libs: vo_outlier_rejector_pair_scores
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// src/outlier_rejector/pair_scores.h: every build of the all-pairs row gives
// PairScore's bits (rigidity's byte-identical output depends on it), on
// random points, coincident points (the trace branch) and zero covariances
// (the 1e-300 clamp).
#include "outlier_rejector/pair_scores.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace vo {
namespace internal {
namespace {

std::vector<PointCov> RandomPoints(std::mt19937* rng, int n) {
  std::uniform_real_distribution<double> pos(-20.0, 20.0), var(1e-4, 0.5), off(-0.05, 0.05);
  std::vector<PointCov> pts(static_cast<std::size_t>(n));
  for (PointCov& p : pts) {
    for (double& x : p.p) x = pos(*rng);
    p.c[0] = var(*rng);
    p.c[3] = var(*rng);
    p.c[5] = var(*rng);
    p.c[1] = off(*rng);
    p.c[2] = off(*rng);
    p.c[4] = off(*rng);
  }
  return pts;
}

TEST(PairScores, EveryKernelGivesPairScoresBits) {
  std::mt19937 rng(20261222);
  const int n = 37;  // not a multiple of any vector width
  std::vector<PointCov> P = RandomPoints(&rng, n), Q = RandomPoints(&rng, n);
  P[5] = P[9];  // coincident in the previous frame only: the trace branch
  P[11] = P[12];  // coincident in both, no covariance: the clamp
  Q[11] = Q[12];
  for (PointCov* p : {&P[11], &P[12], &Q[11], &Q[12]}) {
    for (double& c : p->c) c = 0.0;
  }
  const PointColumns Pc(P), Qc(Q);
  const std::vector<std::string> kernels = PairScoreKernels();
  ASSERT_FALSE(kernels.empty());
  EXPECT_EQ(kernels.back(), "portable");
  for (const std::string& kernel : kernels) {
    for (int a = 0; a < n; ++a) {
      std::vector<double> row(static_cast<std::size_t>(n - a), -1.0);
      ASSERT_TRUE(PairScoreRowWithKernel(kernel, Pc, Qc, a, n, row.data()));
      for (int b = a + 1; b < n; ++b) {
        const double want = PairScore(P[a], P[b], Q[a], Q[b]);
        const double got = row[static_cast<std::size_t>(b - a - 1)];
        EXPECT_EQ(std::memcmp(&want, &got, sizeof want), 0)
            << kernel << " pair " << a << ", " << b << ": " << got << " vs " << want;
      }
    }
  }
  EXPECT_FALSE(PairScoreRowWithKernel("no_such_kernel", Pc, Qc, 0, n, nullptr));
}

TEST(PairScores, CoincidentPointsUseTheTraceAndZeroVarianceIsClamped) {
  PointCov a{{1.0, 2.0, 3.0}, {0.3, 0.0, 0.0, 0.6, 0.0, 0.9}};
  PointCov b = a;
  PointCov c{{1.0, 2.0, 5.0}, {0.3, 0.0, 0.0, 0.6, 0.0, 0.9}};
  // prev: coincident (variance (0.6 + 1.2 + 1.8) / 3 = 1.2), curr: 2 apart
  // along z (variance 0.9 + 0.9): 4 / 3.0.
  EXPECT_DOUBLE_EQ(PairScore(a, b, a, c), 4.0 / 3.0);
  PointCov z{{0.0, 0.0, 0.0}, {0, 0, 0, 0, 0, 0}}, y{{1.0, 0.0, 0.0}, {0, 0, 0, 0, 0, 0}};
  EXPECT_DOUBLE_EQ(PairScore(z, z, z, y), 1.0 / 1e-300);
}

}  // namespace
}  // namespace internal
}  // namespace vo
