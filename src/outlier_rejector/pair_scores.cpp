// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "outlier_rejector/pair_scores.h"

#include <algorithm>
#include <cmath>

#include "core/cpu_dispatch.h"

namespace vo {
namespace internal {
namespace {

// Length of a - b and the variance of that length from the two covariances
// (first-order: projection on the unit direction; trace / 3 when a == b).
void LengthAndVariance(const PointCov& a, const PointCov& b, double* length, double* var) {
  const double d0 = a.p[0] - b.p[0], d1 = a.p[1] - b.p[1], d2 = a.p[2] - b.p[2];
  double s[6];
  for (int k = 0; k < 6; ++k) s[k] = a.c[k] + b.c[k];
  const double l2 = d0 * d0 + d1 * d1 + d2 * d2;
  *length = std::sqrt(l2);
  if (l2 > 0.0) {
    const double q = d0 * (s[0] * d0 + s[1] * d1 + s[2] * d2) +
                     d1 * (s[1] * d0 + s[3] * d1 + s[4] * d2) +
                     d2 * (s[2] * d0 + s[4] * d1 + s[5] * d2);
    *var = q / l2;  // u^T S u with u = d / |d|
  } else {
    *var = (s[0] + s[3] + s[5]) / 3.0;  // direction undefined
  }
}

// ---- One row of all pairs, vectorised across b.

// LengthAndVariance(x, column point b) of one frame: x's 9 values are
// scalars and the columns restrict pointers (read through memory the loop
// over b did not vectorise).
struct ColumnPoint {
  double x0, x1, x2, x3, x4, x5, x6, x7, x8;
  const double *__restrict c0, *__restrict c1, *__restrict c2, *__restrict c3, *__restrict c4,
      *__restrict c5, *__restrict c6, *__restrict c7, *__restrict c8;
};

ColumnPoint ColumnsOf(const PointColumns& X, int a) {
  const auto& v = X.v;
  return {v[0][a], v[1][a], v[2][a], v[3][a], v[4][a], v[5][a], v[6][a], v[7][a], v[8][a],
          v[0].data(), v[1].data(), v[2].data(), v[3].data(), v[4].data(), v[5].data(),
          v[6].data(), v[7].data(), v[8].data()};
}

inline __attribute__((always_inline)) void SideLengthAndVariance(const ColumnPoint& X, int b,
                                                                 double* length, double* var) {
  const double d0 = X.x0 - X.c0[b], d1 = X.x1 - X.c1[b], d2 = X.x2 - X.c2[b];
  const double s0 = X.x3 + X.c3[b], s1 = X.x4 + X.c4[b], s2 = X.x5 + X.c5[b],
               s3 = X.x6 + X.c6[b], s4 = X.x7 + X.c7[b], s5 = X.x8 + X.c8[b];
  const double l2 = d0 * d0 + d1 * d1 + d2 * d2;
  *length = std::sqrt(l2);
  const double q = d0 * (s0 * d0 + s1 * d1 + s2 * d2) + d1 * (s1 * d0 + s3 * d1 + s4 * d2) +
                   d2 * (s2 * d0 + s4 * d1 + s5 * d2);
  *var = l2 > 0.0 ? q / l2 : (s0 + s3 + s5) / 3.0;
}

// PairScore(P[a], P[b], Q[a], Q[b]) for b in [a + 1, n) into out[b - a - 1],
// each score the same operations in the same order as PairScore's (the
// length's direction test a select instead of a branch), so that it
// vectorises across b (issue 17, session 19: all pairs were 6 % of best's
// frame, most of it the scalar divisions and square roots).
inline __attribute__((always_inline)) void PairScoreRowBody(const PointColumns& P,
                                                            const PointColumns& Q, int a, int n,
                                                            double* __restrict out) {
  const ColumnPoint p = ColumnsOf(P, a), q = ColumnsOf(Q, a);
  for (int b = a + 1; b < n; ++b) {
    double lp, vp, lq, vq;
    SideLengthAndVariance(p, b, &lp, &vp);
    SideLengthAndVariance(q, b, &lq, &vq);
    const double delta = lq - lp;
    const double v = vp + vq;
    out[b - a - 1] = delta * delta / (v < 1e-300 ? 1e-300 : v);  // std::max(v, 1e-300)
  }
}

using PairScoreRowFn = void (*)(const PointColumns&, const PointColumns&, int, int, double*);

void PairScoreRowPortable(const PointColumns& P, const PointColumns& Q, int a, int n,
                          double* out) {
  PairScoreRowBody(P, Q, a, n, out);
}

#if VO_HAVE_AVX2_DISPATCH
__attribute__((target("avx2"))) void PairScoreRowAvx2(const PointColumns& P,
                                                      const PointColumns& Q, int a, int n,
                                                      double* out) {
  PairScoreRowBody(P, Q, a, n, out);
}
// AVX-512F has fused multiply-adds; none may be formed (the same bits as
// the portable build; GCC's pragma: other compilers go without this build).
#if !defined(__clang__)
#define VO_PAIR_SCORES_AVX512 1
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
__attribute__((target("avx512f"))) void PairScoreRowAvx512(const PointColumns& P,
                                                           const PointColumns& Q, int a, int n,
                                                           double* out) {
  PairScoreRowBody(P, Q, a, n, out);
}
#pragma GCC pop_options
#endif
#endif

using Kernel = NamedKernel<PairScoreRowFn>;

std::vector<Kernel> Supported() {
#if VO_HAVE_AVX2_DISPATCH && defined(VO_PAIR_SCORES_AVX512)
  const PairScoreRowFn avx512 = &PairScoreRowAvx512;
#else
  const PairScoreRowFn avx512 = nullptr;
#endif
#if VO_HAVE_AVX2_DISPATCH
  const PairScoreRowFn avx2 = &PairScoreRowAvx2;
#else
  const PairScoreRowFn avx2 = nullptr;
#endif
  return SupportedKernels<PairScoreRowFn>(avx512, avx2, &PairScoreRowPortable);
}

}  // namespace

PointCov Pack(const StereoFeature& f) {
  const Eigen::Matrix3d& C = f.covariance;
  return {{f.p_cam.x(), f.p_cam.y(), f.p_cam.z()},
          {C(0, 0), 0.5 * (C(0, 1) + C(1, 0)), 0.5 * (C(0, 2) + C(2, 0)), C(1, 1),
           0.5 * (C(1, 2) + C(2, 1)), C(2, 2)}};
}

double PairScore(const PointCov& pi, const PointCov& pj, const PointCov& qi, const PointCov& qj) {
  double lp, vp, lq, vq;
  LengthAndVariance(pi, pj, &lp, &vp);
  LengthAndVariance(qi, qj, &lq, &vq);
  const double delta = lq - lp;
  return delta * delta / std::max(vp + vq, 1e-300);
}

PointColumns::PointColumns(const std::vector<PointCov>& pts) {
  for (std::vector<double>& col : v) col.resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (int k = 0; k < 3; ++k) v[k][i] = pts[i].p[k];
    for (int k = 0; k < 6; ++k) v[3 + k][i] = pts[i].c[k];
  }
}

void PairScoreRow(const PointColumns& P, const PointColumns& Q, int a, int n, double* out) {
  static const PairScoreRowFn fn = Supported().front().fn;
  fn(P, Q, a, n, out);
}

std::vector<std::string> PairScoreKernels() { return KernelNames(Supported()); }

bool PairScoreRowWithKernel(const std::string& kernel, const PointColumns& P,
                            const PointColumns& Q, int a, int n, double* out) {
  const PairScoreRowFn fn = FindKernel(Supported(), kernel);
  if (fn == nullptr) return false;
  fn(P, Q, a, n, out);
  return true;
}

}  // namespace internal
}  // namespace vo
