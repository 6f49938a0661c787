// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "tracker/normal_equations.h"

#include <cstring>

#include "core/cpu_dispatch.h"

namespace vo {
namespace internal {
namespace {

constexpr int kP = kNormalEquationParams;

// Plain loops on purpose: with no reassociation (no -ffast-math) and no FMA
// (not enabled for these targets) every build computes each entry as the
// same sequence of products and sums.
inline __attribute__((always_inline)) void Body(const double* rows, const double* res, int n,
                                                double* H, double* b) {
  double U[kP * kP];
  double B[kP];
  for (int i = 0; i < kP * kP; ++i) U[i] = 0.0;
  for (int i = 0; i < kP; ++i) B[i] = 0.0;
  for (int p = 0; p < n; ++p) {
    const double* r = rows + static_cast<long>(p) * kP;
    const double e = res[p];
#pragma GCC unroll 10
    for (int i = 0; i < kP; ++i) {
      const double ri = r[i];
      for (int j = i; j < kP; ++j) U[i * kP + j] += ri * r[j];
      B[i] += e * ri;
    }
  }
  for (int i = 0; i < kP; ++i) {
    for (int j = i; j < kP; ++j) H[i * kP + j] = H[j * kP + i] = U[i * kP + j];
    b[i] = B[i];
  }
}

using Fn = void (*)(const double*, const double*, int, double*, double*);

void Portable(const double* rows, const double* res, int n, double* H, double* b) {
  Body(rows, res, n, H, b);
}

using Kernel = NamedKernel<Fn>;

#if VO_HAVE_AVX2_DISPATCH
__attribute__((target("avx2"))) void Avx2(const double* rows, const double* res, int n,
                                          double* H, double* b) {
  Body(rows, res, n, H, b);
}

// AVX-512F has fused multiply-adds, which would change the bits: this build
// keeps every product and sum separate (fp-contract off; GCC only, where the
// pragma exists: other compilers do without this kernel).
#if !defined(__clang__)
#define VO_NORMAL_EQUATIONS_AVX512 1
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
__attribute__((target("avx512f"))) void Avx512(const double* rows, const double* res, int n,
                                               double* H, double* b) {
  Body(rows, res, n, H, b);
}
#pragma GCC pop_options
#endif
#endif

std::vector<Kernel> Supported() {
#if VO_HAVE_AVX2_DISPATCH && defined(VO_NORMAL_EQUATIONS_AVX512)
  const Fn avx512 = &Avx512;
#else
  const Fn avx512 = nullptr;
#endif
#if VO_HAVE_AVX2_DISPATCH
  const Fn avx2 = &Avx2;
#else
  const Fn avx2 = nullptr;
#endif
  return SupportedKernels<Fn>(avx512, avx2, &Portable);
}

const Kernel& Chosen() {
  static const Kernel kernel = Supported().front();
  return kernel;
}

}  // namespace

void NormalEquations10(const double* rows, const double* res, int n, double* H, double* b) {
  Chosen().fn(rows, res, n, H, b);
}

std::vector<std::string> NormalEquationKernels() { return KernelNames(Supported()); }

bool NormalEquations10WithKernel(const std::string& kernel, const double* rows, const double* res,
                                 int n, double* H, double* b) {
  const Fn fn = FindKernel(Supported(), kernel);
  if (fn == nullptr) return false;
  fn(rows, res, n, H, b);
  return true;
}

}  // namespace internal
}  // namespace vo
