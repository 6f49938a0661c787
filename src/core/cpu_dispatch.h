// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Run-time choice of a kernel's AVX2 (or AVX-512) build (issue 17). Kernels that use it
// are written once as an always_inline body with a portable and a
// __attribute__((target("avx2"))) wrapper (no FMA: the same bits on both),
// chosen by a function pointer rather than target_clones' ifunc, whose
// resolver runs before the sanitizer runtimes start (google/sanitizers#342).
#pragma once

#include <string>
#include <vector>

namespace vo {
namespace internal {

#if defined(__x86_64__) && defined(__GNUC__)
#define VO_HAVE_AVX2_DISPATCH 1
#else
#define VO_HAVE_AVX2_DISPATCH 0
#endif

/// True when this CPU runs AVX2 code (false off x86-64 / GCC-compatible compilers).
inline bool CpuHasAvx2() {
#if VO_HAVE_AVX2_DISPATCH
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

/// True when this CPU runs AVX-512F (and, for the second, AVX-512BW) code.
inline bool CpuHasAvx512f() {
#if VO_HAVE_AVX2_DISPATCH
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}
inline bool CpuHasAvx512bw() {
#if VO_HAVE_AVX2_DISPATCH
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw");
#else
  return false;
#endif
}

/// avx2 when the CPU has it and it is not null, else portable.
template <class Fn>
Fn PickAvx2(Fn portable, Fn avx2) {
  return avx2 != nullptr && CpuHasAvx2() ? avx2 : portable;
}

/// A kernel build and its name ("avx512f", "avx2", "portable"), for the
/// kernels whose builds a test compares (a list of the builds this CPU runs,
/// the chosen one first).
template <class Fn>
struct NamedKernel {
  Fn fn;
  const char* name;
};

template <class Fn>
std::vector<std::string> KernelNames(const std::vector<NamedKernel<Fn>>& kernels) {
  std::vector<std::string> names;
  for (const NamedKernel<Fn>& k : kernels) names.emplace_back(k.name);
  return names;
}

/// The builds this CPU runs, the fastest first: `avx512f` and `avx2` may be
/// null where they are not compiled.
template <class Fn>
std::vector<NamedKernel<Fn>> SupportedKernels(Fn avx512f, Fn avx2, Fn portable) {
  std::vector<NamedKernel<Fn>> k;
  if (avx512f != nullptr && CpuHasAvx512f()) k.push_back({avx512f, "avx512f"});
  if (avx2 != nullptr && CpuHasAvx2()) k.push_back({avx2, "avx2"});
  k.push_back({portable, "portable"});
  return k;
}

/// The build called `name`, or null.
template <class Fn>
Fn FindKernel(const std::vector<NamedKernel<Fn>>& kernels, const std::string& name) {
  for (const NamedKernel<Fn>& k : kernels) {
    if (name == k.name) return k.fn;
  }
  return nullptr;
}

}  // namespace internal
}  // namespace vo
