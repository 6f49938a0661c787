// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "tracker/warp_residuals.h"

#include <cstdint>

#include <Eigen/Core>

#include "core/cpu_dispatch.h"
#include "tracker/bilinear.h"

#if VO_HAVE_AVX2_DISPATCH
#include <immintrin.h>
#endif

namespace vo {
namespace internal {
namespace {

// Pixel i of the trial, as Evaluate computes it (Eigen's 2 x 2 product, then
// t; the dot product; the quotient per component).
bool OnePixel(const WarpTrial& w, const Eigen::Matrix2d& A, const Eigen::Vector2d& t,
              const Eigen::Vector2d& g, int i, double* res) {
  const Eigen::Vector2d x(w.xs_x[i], w.xs_y[i]);
  const Eigen::Vector2d num = A * x + t;
  const double den = 1.0 + g.dot(x);
  if (!(den > 0.1)) return false;
  const Eigen::Vector2d q = num / den;
  const Eigen::Vector2d y = Eigen::Vector2d(w.uref_x, w.uref_y) + q;
  double v;
  if (!Bilinear(*w.image, y.x(), y.y(), &v)) return false;
  res[i] = w.th[8] * v + w.th[9] - w.templ[i];
  return true;
}

void Params(const WarpTrial& w, Eigen::Matrix2d* A, Eigen::Vector2d* t, Eigen::Vector2d* g) {
  *A << w.th[0], w.th[1], w.th[2], w.th[3];
  *t = Eigen::Vector2d(w.th[4], w.th[5]);
  *g = Eigen::Vector2d(w.th[6], w.th[7]);
}

bool PixelsFrom(const WarpTrial& w, int first, double* res) {
  Eigen::Matrix2d A;
  Eigen::Vector2d t, g;
  Params(w, &A, &t, &g);
  for (int i = first; i < w.n; ++i) {
    if (!OnePixel(w, A, t, g, i, res)) return false;
  }
  return true;
}

bool Portable(const WarpTrial& w, double* res) { return PixelsFrom(w, 0, res); }

using Fn = bool (*)(const WarpTrial&, double*);
using Kernel = NamedKernel<Fn>;

#if VO_HAVE_AVX2_DISPATCH && !defined(__clang__)
#define VO_WARP_RESIDUALS_AVX512 1
// Eight pixels per step in the scalar form's order of operations, products
// and sums kept separate (fp-contract off: AVX-512F has fused multiply-adds);
// the four bytes of a sample's cell from two 32-bit gathers where every lane's
// cell leaves room for a 4-byte read in its row, else from scalar loads. The
// last n mod 8 pixels go through the scalar form. GCC 12 warns inside its own
// AVX-512 intrinsics (their undefined pass-through operands: GCC PR105593).
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512f,avx512vl"))) bool Avx512(const WarpTrial& w, double* res) {
  const cv::Mat& img = *w.image;
  const double* th = w.th;
  const __m512d a00 = _mm512_set1_pd(th[0]), a01 = _mm512_set1_pd(th[1]);
  const __m512d a10 = _mm512_set1_pd(th[2]), a11 = _mm512_set1_pd(th[3]);
  const __m512d tx = _mm512_set1_pd(th[4]), ty = _mm512_set1_pd(th[5]);
  const __m512d g0 = _mm512_set1_pd(th[6]), g1 = _mm512_set1_pd(th[7]);
  const __m512d alpha = _mm512_set1_pd(th[8]), beta = _mm512_set1_pd(th[9]);
  const __m512d ux = _mm512_set1_pd(w.uref_x), uy = _mm512_set1_pd(w.uref_y);
  const __m512d one = _mm512_set1_pd(1.0), min_den = _mm512_set1_pd(0.1);
  const __m512d zero = _mm512_setzero_pd();
  const __m512d x_max = _mm512_set1_pd(img.cols - 1), y_max = _mm512_set1_pd(img.rows - 1);
  const __m256i cell_x_max = _mm256_set1_epi32(img.cols - 2);
  const __m256i cell_y_max = _mm256_set1_epi32(img.rows - 2);
  const __m256i gather_x_max = _mm256_set1_epi32(img.cols - 4);
  const auto step = static_cast<int>(img.step[0]);
  const __m256i vstep = _mm256_set1_epi32(step);
  const __m256i low_byte = _mm256_set1_epi32(0xff);
  const std::uint8_t* base = img.ptr<std::uint8_t>(0);
  int i = 0;
  for (; i + 8 <= w.n; i += 8) {
    const __m512d x = _mm512_loadu_pd(w.xs_x + i), y = _mm512_loadu_pd(w.xs_y + i);
    const __m512d nx = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(a00, x), _mm512_mul_pd(a01, y)), tx);
    const __m512d ny = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(a10, x), _mm512_mul_pd(a11, y)), ty);
    const __m512d den = _mm512_add_pd(one, _mm512_add_pd(_mm512_mul_pd(g0, x), _mm512_mul_pd(g1, y)));
    if (_mm512_cmp_pd_mask(den, min_den, _CMP_GT_OQ) != 0xff) return false;
    const __m512d px = _mm512_add_pd(ux, _mm512_div_pd(nx, den));
    const __m512d py = _mm512_add_pd(uy, _mm512_div_pd(ny, den));
    const __mmask8 in = _mm512_cmp_pd_mask(px, zero, _CMP_GE_OQ) &
                        _mm512_cmp_pd_mask(py, zero, _CMP_GE_OQ) &
                        _mm512_cmp_pd_mask(px, x_max, _CMP_LE_OQ) &
                        _mm512_cmp_pd_mask(py, y_max, _CMP_LE_OQ);
    if (in != 0xff) return false;
    // Bilinear's cell: truncation, clamped to the last full cell.
    const __m256i cx = _mm256_min_epi32(_mm512_cvttpd_epi32(px), cell_x_max);
    const __m256i cy = _mm256_min_epi32(_mm512_cvttpd_epi32(py), cell_y_max);
    if (_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_or_si256(cx, cy))) != 0) {
      return false;  // a 1-pixel-wide image
    }
    const __m512d fx = _mm512_sub_pd(px, _mm512_cvtepi32_pd(cx));
    const __m512d fy = _mm512_sub_pd(py, _mm512_cvtepi32_pd(cy));
    __m256i q0, q1;  // per lane: bytes (c, c + 1) of rows cy and cy + 1 in bits 0-15
    const __m256i offset = _mm256_add_epi32(_mm256_mullo_epi32(cy, vstep), cx);
    if (_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(cx, gather_x_max))) == 0) {
      q0 = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base), offset, 1);
      q1 = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base), _mm256_add_epi32(offset, vstep), 1);
    } else {
      alignas(32) int off[8], v0[8], v1[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(off), offset);
      for (int k = 0; k < 8; ++k) {
        const std::uint8_t* p = base + off[k];
        v0[k] = p[0] | (p[1] << 8);
        v1[k] = p[step] | (p[step + 1] << 8);
      }
      q0 = _mm256_load_si256(reinterpret_cast<const __m256i*>(v0));
      q1 = _mm256_load_si256(reinterpret_cast<const __m256i*>(v1));
    }
    const __m256i r00 = _mm256_and_si256(q0, low_byte);
    const __m256i r01 = _mm256_and_si256(_mm256_srli_epi32(q0, 8), low_byte);
    const __m256i r10 = _mm256_and_si256(q1, low_byte);
    const __m256i r11 = _mm256_and_si256(_mm256_srli_epi32(q1, 8), low_byte);
    const __m512d top = _mm512_add_pd(_mm512_cvtepi32_pd(r00),
                                      _mm512_mul_pd(fx, _mm512_cvtepi32_pd(_mm256_sub_epi32(r01, r00))));
    const __m512d bot = _mm512_add_pd(_mm512_cvtepi32_pd(r10),
                                      _mm512_mul_pd(fx, _mm512_cvtepi32_pd(_mm256_sub_epi32(r11, r10))));
    const __m512d v = _mm512_add_pd(top, _mm512_mul_pd(fy, _mm512_sub_pd(bot, top)));
    const __m512d r = _mm512_sub_pd(_mm512_add_pd(_mm512_mul_pd(alpha, v), beta),
                                    _mm512_loadu_pd(w.templ + i));
    _mm512_storeu_pd(res + i, r);
  }
  // The scalar remainder runs with the upper register state cleared: GCC 12
  // emits this call as a tail jump without its vzeroupper, and the legacy-SSE
  // code after it then ran ~50 % slower (jpl's tracker 6.6 -> 9.9 ms per frame).
  _mm256_zeroupper();
  return PixelsFrom(w, i, res);
}
#pragma GCC diagnostic pop
#pragma GCC pop_options
#endif

std::vector<Kernel> Supported() {
#if defined(VO_WARP_RESIDUALS_AVX512)
  const Fn avx512 = CpuHasAvx512f() && __builtin_cpu_supports("avx512vl") ? &Avx512 : nullptr;
#else
  const Fn avx512 = nullptr;
#endif
  return SupportedKernels<Fn>(avx512, nullptr, &Portable);
}

const Kernel& Chosen() {
  static const Kernel kernel = Supported().front();
  return kernel;
}

}  // namespace

bool WarpResiduals(const WarpTrial& trial, double* res) { return Chosen().fn(trial, res); }

std::vector<std::string> WarpResidualKernels() { return KernelNames(Supported()); }

bool WarpResidualsWithKernel(const std::string& kernel, const WarpTrial& trial, double* res) {
  const Fn fn = FindKernel(Supported(), kernel);
  return fn != nullptr && fn(trial, res);
}

}  // namespace internal
}  // namespace vo
