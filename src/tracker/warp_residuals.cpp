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

// The warp of pixel i as Evaluate computes it (Eigen's 2 x 2 product, then t;
// the dot product; the quotient per component): its offset x, the warped
// offset q, the denominator and the image position y; false for a
// denominator not above 0.1.
bool WarpPixel(const WarpTrial& w, const Eigen::Matrix2d& A, const Eigen::Vector2d& t,
               const Eigen::Vector2d& g, int i, Eigen::Vector2d* x, Eigen::Vector2d* q,
               double* den, Eigen::Vector2d* y) {
  *x = Eigen::Vector2d(w.xs_x[i], w.xs_y[i]);
  const Eigen::Vector2d num = A * *x + t;
  *den = 1.0 + g.dot(*x);
  if (!(*den > 0.1)) return false;
  *q = num / *den;
  *y = Eigen::Vector2d(w.uref_x, w.uref_y) + *q;
  return true;
}

// Pixel i of the trial.
bool OnePixel(const WarpTrial& w, const Eigen::Matrix2d& A, const Eigen::Vector2d& t,
              const Eigen::Vector2d& g, int i, double* res) {
  Eigen::Vector2d x, q, y;
  double den, v;
  if (!WarpPixel(w, A, t, g, i, &x, &q, &den, &y)) return false;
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

// Pixel i with its value and Jacobian row, as Evaluate computes them.
__attribute__((noinline)) bool OnePixelWithRow(const WarpTrial& w, int i, double* res,
                                               double* warped, double* rows) {
  Eigen::Matrix2d A;
  Eigen::Vector2d t, g, x, q, y;
  Params(w, &A, &t, &g);
  double den, v, gx = 0.0, gy = 0.0;
  if (!WarpPixel(w, A, t, g, i, &x, &q, &den, &y)) return false;
  if (!SampleWithGradient(*w.image, y.x(), y.y(), &v, &gx, &gy)) return false;
  const double alpha = w.th[8];
  res[i] = alpha * v + w.th[9] - w.templ[i];
  warped[i] = v;
  const double ax = alpha * gx / den, ay = alpha * gy / den;
  double* row = rows + static_cast<std::ptrdiff_t>(i) * kWarpParams;
  row[0] = ax * x.x();
  row[1] = ax * x.y();
  row[2] = ay * x.x();
  row[3] = ay * x.y();
  row[4] = ax;
  row[5] = ay;
  // dy/dg_j = -w x_j / den.
  const double gw = ax * q.x() + ay * q.y();
  row[6] = -gw * x.x();
  row[7] = -gw * x.y();
  row[8] = v;
  row[9] = 1.0;
  return true;
}

bool RowsFrom(const WarpTrial& w, int first, double* res, double* warped, double* rows) {
  for (int i = first; i < w.n; ++i) {
    if (!OnePixelWithRow(w, i, res, warped, rows)) return false;
  }
  return true;
}

bool PortableRows(const WarpTrial& w, double* res, double* warped, double* rows) {
  return RowsFrom(w, 0, res, warped, rows);
}

using Fn = bool (*)(const WarpTrial&, double*);
using RowsFn = bool (*)(const WarpTrial&, double*, double*, double*);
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
// The trial's parameters in every lane.
struct Lanes {
  __m512d a00, a01, a10, a11, tx, ty, g0, g1, alpha, beta, ux, uy;
};

__attribute__((always_inline, target("avx512f,avx512vl"))) inline Lanes Broadcast(
    const WarpTrial& w) {
  const double* th = w.th;
  return {_mm512_set1_pd(th[0]), _mm512_set1_pd(th[1]), _mm512_set1_pd(th[2]),
          _mm512_set1_pd(th[3]), _mm512_set1_pd(th[4]), _mm512_set1_pd(th[5]),
          _mm512_set1_pd(th[6]), _mm512_set1_pd(th[7]), _mm512_set1_pd(th[8]),
          _mm512_set1_pd(th[9]), _mm512_set1_pd(w.uref_x), _mm512_set1_pd(w.uref_y)};
}

// WarpPixel for pixels i .. i + 7: x, y their offsets, q the warped offsets,
// den the denominators; false when one is not above 0.1.
__attribute__((always_inline, target("avx512f,avx512vl"))) inline bool WarpLanes(
    const Lanes& p, const WarpTrial& w, int i, __m512d* x, __m512d* y, __m512d* qx, __m512d* qy,
    __m512d* den) {
  *x = _mm512_loadu_pd(w.xs_x + i);
  *y = _mm512_loadu_pd(w.xs_y + i);
  const __m512d nx =
      _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(p.a00, *x), _mm512_mul_pd(p.a01, *y)), p.tx);
  const __m512d ny =
      _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(p.a10, *x), _mm512_mul_pd(p.a11, *y)), p.ty);
  *den = _mm512_add_pd(_mm512_set1_pd(1.0),
                       _mm512_add_pd(_mm512_mul_pd(p.g0, *x), _mm512_mul_pd(p.g1, *y)));
  if (_mm512_cmp_pd_mask(*den, _mm512_set1_pd(0.1), _CMP_GT_OQ) != 0xff) return false;
  *qx = _mm512_div_pd(nx, *den);
  *qy = _mm512_div_pd(ny, *den);
  return true;
}

// Byte c of each 32-bit lane of q.
__attribute__((always_inline, target("avx512f,avx512vl"))) inline __m256i ByteOf(__m256i q, int c) {
  return _mm256_and_si256(_mm256_srli_epi32(q, 8 * c), _mm256_set1_epi32(0xff));
}

// Bilinear's row interpolation a + f (b - a) of the lanes' bytes a, b.
__attribute__((always_inline, target("avx512f,avx512vl"))) inline __m512d RowInterp(__m256i a,
                                                                                   __m256i b,
                                                                                   __m512d f) {
  return _mm512_add_pd(_mm512_cvtepi32_pd(a),
                       _mm512_mul_pd(f, _mm512_cvtepi32_pd(_mm256_sub_epi32(b, a))));
}

// The gathers' byte offsets are 32-bit: an image of 2 GiB or more takes the
// scalar form.
bool GathersReach(const cv::Mat& img) {
  return static_cast<double>(img.step[0]) * img.rows < 2147483647.0;
}

__attribute__((target("avx512f,avx512vl"))) bool Avx512(const WarpTrial& w, double* res) {
  const cv::Mat& img = *w.image;
  if (!GathersReach(img)) return PixelsFrom(w, 0, res);
  const Lanes p = Broadcast(w);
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
    __m512d x, y, qx, qy, den;
    if (!WarpLanes(p, w, i, &x, &y, &qx, &qy, &den)) return false;
    const __m512d px = _mm512_add_pd(p.ux, qx), py = _mm512_add_pd(p.uy, qy);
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
      q1 = _mm256_i32gather_epi32(reinterpret_cast<const int*>(base),
                                  _mm256_add_epi32(offset, vstep), 1);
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
    const __m512d top = RowInterp(r00, r01, fx), bot = RowInterp(r10, r11, fx);
    const __m512d v = _mm512_add_pd(top, _mm512_mul_pd(fy, _mm512_sub_pd(bot, top)));
    const __m512d r = _mm512_sub_pd(_mm512_add_pd(_mm512_mul_pd(p.alpha, v), p.beta),
                                    _mm512_loadu_pd(w.templ + i));
    _mm512_storeu_pd(res + i, r);
  }
  // The scalar remainder runs with the upper register state cleared: GCC 12
  // emits this call as a tail jump without its vzeroupper, and the legacy-SSE
  // code after it then ran ~50 % slower (jpl's tracker 6.6 -> 9.9 ms per frame).
  _mm256_zeroupper();
  return PixelsFrom(w, i, res);
}

// The row interpolation over columns c - 1 and c of gathered row r (rows
// -1..2 as 0..3, columns -1..2 as bytes 0..3).
__attribute__((always_inline, target("avx512f,avx512vl"))) inline __m512d H(const __m256i* q,
                                                                           int r, int c,
                                                                           __m512d f) {
  return RowInterp(ByteOf(q[r], c), ByteOf(q[r], c + 1), f);
}

__attribute__((always_inline, target("avx512f,avx512vl"))) inline __m512d Negated(__m512d a) {
  const __m512i sign = _mm512_set1_epi64(static_cast<long long>(0x8000000000000000ULL));
  return _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(a), sign));
}

// SampleWithGradient's value and gradient for 8 lanes whose five samples all
// take the centre's cells shifted by one (its fast path), from one 4 x 4
// neighbourhood per lane: four 32-bit gathers of columns -1..2 of rows
// -1..2. False when a lane is off that path (the caller then takes the
// scalar form for the block).
__attribute__((always_inline, target("avx512f,avx512vl"))) inline bool GradientSamples8(
    const cv::Mat& img, __m512d px, __m512d py, __m512d* v, __m512d* gx, __m512d* gy) {
  const __m512d one = _mm512_set1_pd(1.0), zero = _mm512_setzero_pd();
  const __m512d xm1 = _mm512_sub_pd(px, one), xp1 = _mm512_add_pd(px, one);
  const __m512d ym1 = _mm512_sub_pd(py, one), yp1 = _mm512_add_pd(py, one);
  const __mmask8 inside = _mm512_cmp_pd_mask(xm1, zero, _CMP_GE_OQ) &
                          _mm512_cmp_pd_mask(ym1, zero, _CMP_GE_OQ) &
                          _mm512_cmp_pd_mask(xp1, _mm512_set1_pd(img.cols - 2), _CMP_LT_OQ) &
                          _mm512_cmp_pd_mask(yp1, _mm512_set1_pd(img.rows - 2), _CMP_LT_OQ);
  if (inside != 0xff) return false;
  const __m256i one_i = _mm256_set1_epi32(1);
  const __m256i x0 = _mm512_cvttpd_epi32(px), y0 = _mm512_cvttpd_epi32(py);
  const __m256i x0m = _mm256_sub_epi32(x0, one_i), x0p = _mm256_add_epi32(x0, one_i);
  const __m256i y0m = _mm256_sub_epi32(y0, one_i), y0p = _mm256_add_epi32(y0, one_i);
  const __m256i same = _mm256_and_si256(
      _mm256_and_si256(_mm256_cmpeq_epi32(_mm512_cvttpd_epi32(xm1), x0m),
                       _mm256_cmpeq_epi32(_mm512_cvttpd_epi32(xp1), x0p)),
      _mm256_and_si256(_mm256_cmpeq_epi32(_mm512_cvttpd_epi32(ym1), y0m),
                       _mm256_cmpeq_epi32(_mm512_cvttpd_epi32(yp1), y0p)));
  if (_mm256_movemask_ps(_mm256_castsi256_ps(same)) != 0xff) return false;
  const __m512d fx = _mm512_sub_pd(px, _mm512_cvtepi32_pd(x0));
  const __m512d fy = _mm512_sub_pd(py, _mm512_cvtepi32_pd(y0));
  const __m512d fxm = _mm512_sub_pd(xm1, _mm512_cvtepi32_pd(x0m));
  const __m512d fxp = _mm512_sub_pd(xp1, _mm512_cvtepi32_pd(x0p));
  const __m512d fym = _mm512_sub_pd(ym1, _mm512_cvtepi32_pd(y0m));
  const __m512d fyp = _mm512_sub_pd(yp1, _mm512_cvtepi32_pd(y0p));
  const auto step = static_cast<int>(img.step[0]);
  const __m256i vstep = _mm256_set1_epi32(step);
  // Row -1's columns -1..2 start at (y0 - 1) step + x0 - 1.
  const __m256i o = _mm256_add_epi32(_mm256_mullo_epi32(y0m, vstep), x0m);
  const int* base = reinterpret_cast<const int*>(img.ptr<std::uint8_t>(0));
  __m256i q[4];
  for (int r = 0; r < 4; ++r) {
    const __m256i row = _mm256_add_epi32(o, _mm256_mullo_epi32(_mm256_set1_epi32(r), vstep));
    q[r] = _mm256_i32gather_epi32(base, row, 1);
  }
  const __m512d h00 = H(q, 1, 1, fx), h10 = H(q, 2, 1, fx);
  *v = _mm512_add_pd(h00, _mm512_mul_pd(fy, _mm512_sub_pd(h10, h00)));
  const __m512d hm0 = H(q, 1, 0, fxm), hm1 = H(q, 2, 0, fxm);
  const __m512d xm = _mm512_add_pd(hm0, _mm512_mul_pd(fy, _mm512_sub_pd(hm1, hm0)));
  const __m512d hp0 = H(q, 1, 2, fxp), hp1 = H(q, 2, 2, fxp);
  const __m512d xp = _mm512_add_pd(hp0, _mm512_mul_pd(fy, _mm512_sub_pd(hp1, hp0)));
  const __m512d hu = H(q, 0, 1, fx);
  const __m512d ym = _mm512_add_pd(hu, _mm512_mul_pd(fym, _mm512_sub_pd(h00, hu)));
  const __m512d hd = H(q, 3, 1, fx);
  const __m512d yp = _mm512_add_pd(h10, _mm512_mul_pd(fyp, _mm512_sub_pd(hd, h10)));
  const __m512d half = _mm512_set1_pd(0.5);
  *gx = _mm512_mul_pd(half, _mm512_sub_pd(xp, xm));
  *gy = _mm512_mul_pd(half, _mm512_sub_pd(yp, ym));
  return true;
}

__attribute__((target("avx512f,avx512vl"))) bool Avx512Rows(const WarpTrial& w, double* res,
                                                             double* warped, double* rows) {
  if (!GathersReach(*w.image)) return RowsFrom(w, 0, res, warped, rows);
  const Lanes p = Broadcast(w);
  const __m512d alpha = p.alpha;
  int i = 0;
  for (; i + 8 <= w.n; i += 8) {
    __m512d x, y, qx, qy, den;
    if (!WarpLanes(p, w, i, &x, &y, &qx, &qy, &den)) return false;
    __m512d v, gx, gy;
    if (!GradientSamples8(*w.image, _mm512_add_pd(p.ux, qx), _mm512_add_pd(p.uy, qy), &v, &gx,
                          &gy)) {
      for (int k = i; k < i + 8; ++k) {  // a lane off the fast path: the scalar form
        if (!OnePixelWithRow(w, k, res, warped, rows)) return false;
      }
      continue;
    }
    _mm512_storeu_pd(res + i, _mm512_sub_pd(_mm512_add_pd(_mm512_mul_pd(alpha, v), p.beta),
                                            _mm512_loadu_pd(w.templ + i)));
    _mm512_storeu_pd(warped + i, v);
    const __m512d ax = _mm512_div_pd(_mm512_mul_pd(alpha, gx), den);
    const __m512d ay = _mm512_div_pd(_mm512_mul_pd(alpha, gy), den);
    const __m512d gw = _mm512_add_pd(_mm512_mul_pd(ax, qx), _mm512_mul_pd(ay, qy));
    alignas(64) double comp[kWarpParams][8];
    _mm512_store_pd(comp[0], _mm512_mul_pd(ax, x));
    _mm512_store_pd(comp[1], _mm512_mul_pd(ax, y));
    _mm512_store_pd(comp[2], _mm512_mul_pd(ay, x));
    _mm512_store_pd(comp[3], _mm512_mul_pd(ay, y));
    _mm512_store_pd(comp[4], ax);
    _mm512_store_pd(comp[5], ay);
    _mm512_store_pd(comp[6], Negated(_mm512_mul_pd(gw, x)));
    _mm512_store_pd(comp[7], Negated(_mm512_mul_pd(gw, y)));
    _mm512_store_pd(comp[8], v);
    _mm512_store_pd(comp[9], _mm512_set1_pd(1.0));
    double* out = rows + static_cast<std::ptrdiff_t>(i) * kWarpParams;
    for (int k = 0; k < 8; ++k) {
      for (int j = 0; j < kWarpParams; ++j) out[k * kWarpParams + j] = comp[j][k];
    }
  }
  _mm256_zeroupper();  // as Avx512's rest
  return RowsFrom(w, i, res, warped, rows);
}
#pragma GCC diagnostic pop
#pragma GCC pop_options
#endif

// The AVX-512 builds of both kernels, or null where this build or CPU has none.
#if defined(VO_WARP_RESIDUALS_AVX512)
bool RunsAvx512() { return CpuHasAvx512f() && __builtin_cpu_supports("avx512vl"); }
Fn Avx512Residuals() { return RunsAvx512() ? &Avx512 : nullptr; }
RowsFn Avx512Jacobian() { return RunsAvx512() ? &Avx512Rows : nullptr; }
#else
Fn Avx512Residuals() { return nullptr; }
RowsFn Avx512Jacobian() { return nullptr; }
#endif

std::vector<NamedKernel<RowsFn>> SupportedRows() {
  return SupportedKernels<RowsFn>(Avx512Jacobian(), nullptr, &PortableRows);
}

std::vector<Kernel> Supported() {
  return SupportedKernels<Fn>(Avx512Residuals(), nullptr, &Portable);
}

const Kernel& Chosen() {
  static const Kernel kernel = Supported().front();
  return kernel;
}

const NamedKernel<RowsFn>& ChosenRows() {
  static const NamedKernel<RowsFn> kernel = SupportedRows().front();
  return kernel;
}

}  // namespace

bool WarpResiduals(const WarpTrial& trial, double* res) { return Chosen().fn(trial, res); }

std::vector<std::string> WarpResidualKernels() { return KernelNames(Supported()); }

bool WarpResidualsWithKernel(const std::string& kernel, const WarpTrial& trial, double* res) {
  const Fn fn = FindKernel(Supported(), kernel);
  return fn != nullptr && fn(trial, res);
}

bool WarpJacobian(const WarpTrial& trial, double* res, double* warped, double* rows) {
  return ChosenRows().fn(trial, res, warped, rows);
}

bool WarpJacobianWithKernel(const std::string& kernel, const WarpTrial& trial, double* res,
                            double* warped, double* rows) {
  const RowsFn fn = FindKernel(SupportedRows(), kernel);
  return fn != nullptr && fn(trial, res, warped, rows);
}

}  // namespace internal
}  // namespace vo
