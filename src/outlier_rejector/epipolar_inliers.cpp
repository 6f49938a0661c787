// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "outlier_rejector/epipolar_inliers.h"

#include <algorithm>
#include <cmath>

#include "core/cpu_dispatch.h"

namespace vo {
namespace internal {
namespace {

// f: F row-major. The sums in the order Eigen evaluates the fixed-size
// products with 2-lane packets (rows 0-1 of F a as packets, row 2 as a
// 3-term reduction; tested against the Eigen form in
// EpipolarInliers.EveryKernelDecidesAsTheEigenForm).
inline __attribute__((always_inline)) void MaskBody(const double* f, const double* __restrict cu,
                                                    const double* __restrict cv,
                                                    const double* __restrict pu,
                                                    const double* __restrict pv, int n, double t,
                                                    std::uint8_t* __restrict out) {
  const double f0 = f[0], f1 = f[1], f2 = f[2], f3 = f[3], f4 = f[4], f5 = f[5], f6 = f[6],
               f7 = f[7], f8 = f[8];
  for (int i = 0; i < n; ++i) {
    const double u = cu[i], v = cv[i], x = pu[i], y = pv[i];
    const double lp0 = (f0 * u + f1 * v) + f2;
    const double lp1 = (f3 * u + f4 * v) + f5;
    const double lp2 = f6 * u + (f7 * v + f8);
    const double lc0 = (f0 * x + f3 * y) + f6;
    const double lc1 = (f1 * x + f4 * y) + f7;
    const double e = std::abs((x * lp0 + y * lp1) + lp2);
    const bool in = (e <= t * std::sqrt(lp0 * lp0 + lp1 * lp1)) &
                    (e <= t * std::sqrt(lc0 * lc0 + lc1 * lc1));
    out[i] = in ? 1 : 0;
  }
}

using MaskFn = void (*)(const double*, const double*, const double*, const double*,
                        const double*, int, double, std::uint8_t*);

void MaskPortable(const double* f, const double* cu, const double* cv, const double* pu,
                  const double* pv, int n, double t, std::uint8_t* out) {
  MaskBody(f, cu, cv, pu, pv, n, t, out);
}

#if VO_HAVE_AVX2_DISPATCH
__attribute__((target("avx2"))) void MaskAvx2(const double* f, const double* cu,
                                              const double* cv, const double* pu,
                                              const double* pv, int n, double t,
                                              std::uint8_t* out) {
  MaskBody(f, cu, cv, pu, pv, n, t, out);
}
// AVX-512F has fused multiply-adds; none may be formed (GCC's pragma: other
// compilers go without this build).
#if !defined(__clang__)
#define VO_EPIPOLAR_INLIERS_AVX512 1
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
__attribute__((target("avx512f"))) void MaskAvx512(const double* f, const double* cu,
                                                   const double* cv, const double* pu,
                                                   const double* pv, int n, double t,
                                                   std::uint8_t* out) {
  MaskBody(f, cu, cv, pu, pv, n, t, out);
}
#pragma GCC pop_options
#endif
#endif

using Kernel = NamedKernel<MaskFn>;

std::vector<Kernel> Supported() {
#if VO_HAVE_AVX2_DISPATCH && defined(VO_EPIPOLAR_INLIERS_AVX512)
  const MaskFn avx512 = &MaskAvx512;
#else
  const MaskFn avx512 = nullptr;
#endif
#if VO_HAVE_AVX2_DISPATCH
  const MaskFn avx2 = &MaskAvx2;
#else
  const MaskFn avx2 = nullptr;
#endif
  return SupportedKernels<MaskFn>(avx512, avx2, &MaskPortable);
}

MaskFn Chosen() {
  static const MaskFn fn = Supported().front().fn;
  return fn;
}

void RowMajor(const Eigen::Matrix3d& F, double f[9]) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) f[3 * r + c] = F(r, c);
  }
}

int Count(const std::uint8_t* m, int n) {
  int c = 0;
  for (int i = 0; i < n; ++i) c += m[i];
  return c;
}

}  // namespace

EpipolarPoints::EpipolarPoints(const std::vector<Eigen::Vector2d>& x_curr,
                               const std::vector<Eigen::Vector2d>& x_prev) {
  const std::size_t n = std::min(x_curr.size(), x_prev.size());
  cu.resize(n);
  cv.resize(n);
  pu.resize(n);
  pv.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    cu[i] = x_curr[i].x();
    cv[i] = x_curr[i].y();
    pu[i] = x_prev[i].x();
    pv[i] = x_prev[i].y();
  }
}

int EpipolarInlierMask(const Eigen::Matrix3d& F, const EpipolarPoints& pts, double t,
                       std::uint8_t* out) {
  double f[9];
  RowMajor(F, f);
  const int n = pts.size();
  Chosen()(f, pts.cu.data(), pts.cv.data(), pts.pu.data(), pts.pv.data(), n, t, out);
  return Count(out, n);
}

int EpipolarInlierCountAbove(const Eigen::Matrix3d& F, const EpipolarPoints& pts, double t,
                             int best) {
  double f[9];
  RowMajor(F, f);
  const int n = pts.size();
  constexpr int kBlock = 64;
  std::uint8_t m[kBlock];
  int count = 0;
  for (int i = 0; i < n && count + (n - i) > best; i += kBlock) {
    const int len = std::min(kBlock, n - i);
    Chosen()(f, pts.cu.data() + i, pts.cv.data() + i, pts.pu.data() + i, pts.pv.data() + i, len,
             t, m);
    count += Count(m, len);
  }
  return count;
}

std::vector<std::string> EpipolarInlierKernels() { return KernelNames(Supported()); }

bool EpipolarInlierMaskWithKernel(const std::string& kernel, const Eigen::Matrix3d& F,
                                  const EpipolarPoints& pts, double t, std::uint8_t* out) {
  const MaskFn fn = FindKernel(Supported(), kernel);
  if (fn == nullptr) return false;
  double f[9];
  RowMajor(F, f);
  fn(f, pts.cu.data(), pts.cv.data(), pts.pu.data(), pts.pv.data(), pts.size(), t, out);
  return true;
}

}  // namespace internal
}  // namespace vo
