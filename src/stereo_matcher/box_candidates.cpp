// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "stereo_matcher/box_candidates.h"

#include <cmath>

#include "core/cpu_dispatch.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace vo {
namespace internal {
namespace {

// The box test of position k, as brief_stereo has always written it.
inline bool InBox(const BandedFeatures& f, const BoxQuery& q, int k) {
  const double d = q.left_side ? q.x - f.u[k] : f.u[k] - q.x;
  const double dy = q.left_side ? q.y - f.v[k] : f.v[k] - q.y;
  return (d >= q.d_min) & (d <= q.d_max) & (std::abs(dy) <= q.max_dy);
}

int CollectPortable(const BandedFeatures& f, const BoxQuery& q, int* pos,
                    const std::uint8_t** cand) {
  // Column range of the disparity window, widened by 1 px (the box test decides).
  const double u_lo = (q.left_side ? q.x - q.d_max : q.x + q.d_min) - 1.0;
  const double u_hi = (q.left_side ? q.x - q.d_min : q.x + q.d_max) + 1.0;
  int n = 0;
  for (int b = q.b0; b <= q.b1; ++b) {
    const int first = f.start[b], last = f.start[b + 1];
    // The band's first column >= u_lo, as std::lower_bound finds it, by
    // counting the smaller ones (a band is short: ~10 features; a
    // vectorised count has none of the binary search's unpredictable
    // branches, which were a quarter of the matcher's time; session 19).
    int k = first;
    for (int j = first; j < last; ++j) k += f.u[j] < u_lo ? 1 : 0;
    // Written unconditionally, counted when inside (no branch on the box
    // test: its outcome is not predictable).
    for (; k < last && f.u[k] <= u_hi; ++k) {
      pos[n] = k;
      cand[n] = f.rows[k];
      n += InBox(f, q, k) ? 1 : 0;
    }
  }
  return n;
}

#if defined(__x86_64__) && defined(__GNUC__)
// GCC 12 warns inside its own AVX-512 intrinsics (their undefined pass-through
// operands: GCC PR105593); the code here initialises everything it uses.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512f"))) int CollectAvx512(const BandedFeatures& f, const BoxQuery& q,
                                                     int* pos, const std::uint8_t** cand) {
  const __m512d x = _mm512_set1_pd(q.x), y = _mm512_set1_pd(q.y);
  const __m512d d_min = _mm512_set1_pd(q.d_min), d_max = _mm512_set1_pd(q.d_max);
  const __m512d max_dy = _mm512_set1_pd(q.max_dy);
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 0, 0, 0, 0, 0, 0, 0, 0);
  const long long* rows = reinterpret_cast<const long long*>(f.rows);
  int n = 0;
  for (int b = q.b0; b <= q.b1; ++b) {
    const int last = f.start[b + 1];
    for (int j = f.start[b]; j < last; j += 8) {
      const int left = last - j;
      const __mmask8 valid = left >= 8 ? static_cast<__mmask8>(0xff)
                                       : static_cast<__mmask8>((1u << left) - 1u);
      const __m512d u = _mm512_maskz_loadu_pd(valid, f.u + j);
      const __m512d v = _mm512_maskz_loadu_pd(valid, f.v + j);
      // The same IEEE operations as InBox: one subtraction each, |.| exact.
      const __m512d d = q.left_side ? _mm512_sub_pd(x, u) : _mm512_sub_pd(u, x);
      const __m512d dy = _mm512_abs_pd(_mm512_sub_pd(y, v));
      const __mmask8 in = static_cast<__mmask8>(
          valid & _mm512_cmp_pd_mask(d, d_min, _CMP_GE_OQ) &
          _mm512_cmp_pd_mask(d, d_max, _CMP_LE_OQ) & _mm512_cmp_pd_mask(dy, max_dy, _CMP_LE_OQ));
      if (in == 0) continue;
      _mm512_mask_compressstoreu_epi32(pos + n, static_cast<__mmask16>(in),
                                       _mm512_add_epi32(_mm512_set1_epi32(j), lane));
      _mm512_mask_compressstoreu_epi64(cand + n, in, _mm512_maskz_loadu_epi64(valid, rows + j));
      n += __builtin_popcount(static_cast<unsigned>(in));
    }
  }
  return n;
}
#pragma GCC diagnostic pop
#endif

using CollectFn = int (*)(const BandedFeatures&, const BoxQuery&, int*, const std::uint8_t**);

std::vector<NamedKernel<CollectFn>> Supported() {
#if defined(__x86_64__) && defined(__GNUC__)
  return SupportedKernels<CollectFn>(&CollectAvx512, nullptr, &CollectPortable);
#else
  return SupportedKernels<CollectFn>(nullptr, nullptr, &CollectPortable);
#endif
}

// Features with a non-finite column or row take the portable walk (header).
int Run(CollectFn fn, const BandedFeatures& f, const BoxQuery& q, int* pos,
        const std::uint8_t** cand) {
  return f.all_finite ? fn(f, q, pos, cand) : CollectPortable(f, q, pos, cand);
}

}  // namespace

int CollectBoxCandidates(const BandedFeatures& f, const BoxQuery& q, int* pos,
                         const std::uint8_t** cand) {
  static const CollectFn fn = Supported().front().fn;
  return Run(fn, f, q, pos, cand);
}

std::vector<std::string> BoxCandidateKernels() { return KernelNames(Supported()); }

int CollectBoxCandidatesWithKernel(const std::string& kernel, const BandedFeatures& f,
                                   const BoxQuery& q, int* pos, const std::uint8_t** cand) {
  const CollectFn fn = FindKernel(Supported(), kernel);
  return fn == nullptr ? -1 : Run(fn, f, q, pos, cand);
}

}  // namespace internal
}  // namespace vo
