// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// nav_corimg (Doc 6.5 p.14-15). See the header for the score and geometry.
//
// Speed: the cost is the cross term Σu1u2 (n multiply-adds per position); the
// box sums Σu2, Σu2² are O(1) per position with running sums (Doc 6.5 p.15:
// column sums over the current swath, marched along the row, then marched down
// one row). The cross term uses pmaddwd (16-bit x 16-bit, adjacent pairs summed
// into 32 bits) on a "paired" copy of the search image,
//   P[y][x] = S[y][x] | S[y][x+1] << 16,
// so that template column pair (2k, 2k+1) times search columns (x+2k, x+2k+1)
// for 8 (AVX2) or 16 (AVX-512) consecutive positions x is ONE unaligned load of
// P, one pmaddwd with the broadcast pair of template values and one add, with no
// shuffles. Every template row r adds row y+r of P. Accumulation is exact in
// int32 (max 255² · 21² · ... well below 2^31 for templates up to 181x181).
#include "vo/correlation/nav_corimg.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/LU>

#include "vo/config.h"
#include "correlation/lucas_kanade.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define VO_NAVCORIMG_X86 1
#else
#define VO_NAVCORIMG_X86 0
#endif

namespace vo {

Status NavCorimgOptions::Validate() const {
  VO_VALIDATE(std::isfinite(covariance_scale) && covariance_scale > 0.0, "covariance_scale",
              covariance_scale);
  VO_VALIDATE(std::isfinite(min_residual) && min_residual > 0.0 && min_residual <= 1.0,
              "min_residual", min_residual);
  VO_VALIDATE(refine_iterations >= 0 && refine_iterations <= 50, "refine_iterations",
              refine_iterations);
  return OkStatus();
}

namespace {

// Largest template side for which int32 accumulation of Σu1u2 and Σu2² is exact:
// n · 255² < 2^31  ⇔  n < 33025 (181²).
constexpr int kMaxTemplatePixels = 33025;

// Scratch buffers reused across calls (per thread: the library is used from
// several pipelines at once).
struct Workspace {
  std::vector<std::int32_t> paired;   // P, rows x stride
  std::vector<std::int32_t> weights;  // template pairs, t_rows x pairs
  std::vector<std::int32_t> cross;    // one output row, padded
  std::vector<std::int32_t> col_sum, col_sq;
};

Workspace& GetWorkspace() {
  static thread_local Workspace ws;
  return ws;
}

// One output row of Σu1u2 for positions [0, width_padded): `p` points at row y
// of P (stride in int32), `w` at t_rows x pairs weights. The padded width is a
// multiple of the kernel's lane count; P has room for the over-read.
using CrossRowFn = void (*)(const std::int32_t* p, std::ptrdiff_t stride,
                            const std::int32_t* w, int t_rows, int pairs, int width_padded,
                            std::int32_t* out);

void CrossRowScalar(const std::int32_t* p, std::ptrdiff_t stride, const std::int32_t* w,
                    int t_rows, int pairs, int width_padded, std::int32_t* out) {
  for (int x = 0; x < width_padded; ++x) out[x] = 0;
  for (int r = 0; r < t_rows; ++r) {
    const std::int32_t* row = p + r * stride;
    for (int k = 0; k < pairs; ++k) {
      const std::int32_t wk = w[r * pairs + k];
      const std::int32_t w_lo = wk & 0xffff, w_hi = wk >> 16;
      const std::int32_t* q = row + 2 * k;
      for (int x = 0; x < width_padded; ++x) {
        out[x] += (q[x] & 0xffff) * w_lo + (q[x] >> 16) * w_hi;
      }
    }
  }
}

#if VO_NAVCORIMG_X86
// SSE2 is part of x86-64, so this needs no dispatch. 4 positions per vector,
// 4 vectors (16 positions) per block, then single vectors.
void CrossRowSse2(const std::int32_t* p, std::ptrdiff_t stride, const std::int32_t* w,
                  int t_rows, int pairs, int width_padded, std::int32_t* out) {
  int x = 0;
  for (; x + 16 <= width_padded; x += 16) {
    __m128i a0 = _mm_setzero_si128(), a1 = a0, a2 = a0, a3 = a0;
    for (int r = 0; r < t_rows; ++r) {
      const std::int32_t* row = p + r * stride + x;
      const std::int32_t* wr = w + r * pairs;
      for (int k = 0; k < pairs; ++k) {
        const __m128i wk = _mm_set1_epi32(wr[k]);
        const std::int32_t* q = row + 2 * k;
        a0 = _mm_add_epi32(a0, _mm_madd_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(q)), wk));
        a1 = _mm_add_epi32(a1, _mm_madd_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(q + 4)), wk));
        a2 = _mm_add_epi32(a2, _mm_madd_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(q + 8)), wk));
        a3 = _mm_add_epi32(a3, _mm_madd_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(q + 12)), wk));
      }
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), a0);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x + 4), a1);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x + 8), a2);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x + 12), a3);
  }
  for (; x < width_padded; x += 4) {
    __m128i a0 = _mm_setzero_si128();
    for (int r = 0; r < t_rows; ++r) {
      const std::int32_t* row = p + r * stride + x;
      for (int k = 0; k < pairs; ++k) {
        a0 = _mm_add_epi32(a0, _mm_madd_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + 2 * k)),
                                              _mm_set1_epi32(w[r * pairs + k])));
      }
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), a0);
  }
}

__attribute__((target("avx2"))) void CrossRowAvx2(const std::int32_t* p, std::ptrdiff_t stride,
                                                  const std::int32_t* w, int t_rows, int pairs,
                                                  int width_padded, std::int32_t* out) {
  int x = 0;
  for (; x + 32 <= width_padded; x += 32) {
    __m256i a0 = _mm256_setzero_si256(), a1 = a0, a2 = a0, a3 = a0;
    for (int r = 0; r < t_rows; ++r) {
      const std::int32_t* row = p + r * stride + x;
      const std::int32_t* wr = w + r * pairs;
      for (int k = 0; k < pairs; ++k) {
        const __m256i wk = _mm256_set1_epi32(wr[k]);
        const std::int32_t* q = row + 2 * k;
        a0 = _mm256_add_epi32(a0, _mm256_madd_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(q)), wk));
        a1 = _mm256_add_epi32(a1, _mm256_madd_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + 8)), wk));
        a2 = _mm256_add_epi32(a2, _mm256_madd_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + 16)), wk));
        a3 = _mm256_add_epi32(a3, _mm256_madd_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + 24)), wk));
      }
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), a0);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x + 8), a1);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x + 16), a2);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x + 24), a3);
  }
  for (; x < width_padded; x += 8) {
    __m256i a0 = _mm256_setzero_si256();
    for (int r = 0; r < t_rows; ++r) {
      const std::int32_t* row = p + r * stride + x;
      for (int k = 0; k < pairs; ++k) {
        a0 = _mm256_add_epi32(
            a0, _mm256_madd_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + 2 * k)),
                                  _mm256_set1_epi32(w[r * pairs + k])));
      }
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), a0);
  }
}

__attribute__((target("avx512f,avx512bw"))) void CrossRowAvx512(
    const std::int32_t* p, std::ptrdiff_t stride, const std::int32_t* w, int t_rows, int pairs,
    int width_padded, std::int32_t* out) {
  int x = 0;
  for (; x + 64 <= width_padded; x += 64) {
    __m512i a0 = _mm512_setzero_si512(), a1 = a0, a2 = a0, a3 = a0;
    for (int r = 0; r < t_rows; ++r) {
      const std::int32_t* row = p + r * stride + x;
      const std::int32_t* wr = w + r * pairs;
      for (int k = 0; k < pairs; ++k) {
        const __m512i wk = _mm512_set1_epi32(wr[k]);
        const std::int32_t* q = row + 2 * k;
        a0 = _mm512_add_epi32(a0, _mm512_madd_epi16(_mm512_loadu_si512(q), wk));
        a1 = _mm512_add_epi32(a1, _mm512_madd_epi16(_mm512_loadu_si512(q + 16), wk));
        a2 = _mm512_add_epi32(a2, _mm512_madd_epi16(_mm512_loadu_si512(q + 32), wk));
        a3 = _mm512_add_epi32(a3, _mm512_madd_epi16(_mm512_loadu_si512(q + 48), wk));
      }
    }
    _mm512_storeu_si512(out + x, a0);
    _mm512_storeu_si512(out + x + 16, a1);
    _mm512_storeu_si512(out + x + 32, a2);
    _mm512_storeu_si512(out + x + 48, a3);
  }
  for (; x < width_padded; x += 16) {
    __m512i a0 = _mm512_setzero_si512();
    for (int r = 0; r < t_rows; ++r) {
      const std::int32_t* row = p + r * stride + x;
      for (int k = 0; k < pairs; ++k) {
        a0 = _mm512_add_epi32(a0, _mm512_madd_epi16(_mm512_loadu_si512(row + 2 * k),
                                                    _mm512_set1_epi32(w[r * pairs + k])));
      }
    }
    _mm512_storeu_si512(out + x, a0);
  }
}
#endif  // VO_NAVCORIMG_X86

struct Kernel {
  CrossRowFn fn;
  int lanes;  // positions per vector: the padded width is a multiple of this
  const char* name;
};

// Every kernel this CPU can run, fastest first ("scalar" always last).
std::vector<Kernel> SupportedKernels() {
  std::vector<Kernel> k;
#if VO_NAVCORIMG_X86
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw")) {
    k.push_back({&CrossRowAvx512, 16, "avx512bw"});
  }
  if (__builtin_cpu_supports("avx2")) k.push_back({&CrossRowAvx2, 8, "avx2"});
  k.push_back({&CrossRowSse2, 4, "sse2"});  // x86-64 baseline
#endif
  k.push_back({&CrossRowScalar, 1, "scalar"});
  return k;
}

const Kernel& GetKernel() {
  static const Kernel kernel = SupportedKernels().front();
  return kernel;
}

Status CheckInputs(const cv::Mat& templ, const cv::Mat& search, int extra) {
  if (templ.empty() || search.empty()) return InvalidArgumentError("NavCorimg: empty template or search image");
  if (templ.type() != CV_8UC1 || search.type() != CV_8UC1) {
    return InvalidArgumentError("NavCorimg: template and search image must be CV_8UC1");
  }
  if (templ.rows % 2 == 0 || templ.cols % 2 == 0) {
    return InvalidArgumentError("NavCorimg: template size " + std::to_string(templ.cols) + "x" +
                                std::to_string(templ.rows) + " must be odd in both directions");
  }
  if (templ.rows * templ.cols > kMaxTemplatePixels) {
    return InvalidArgumentError("NavCorimg: template larger than 181x181 pixels");
  }
  if (search.rows < templ.rows + extra || search.cols < templ.cols + extra) {
    return InvalidArgumentError("NavCorimg: search image " + std::to_string(search.cols) + "x" +
                                std::to_string(search.rows) + " too small for template " +
                                std::to_string(templ.cols) + "x" + std::to_string(templ.rows));
  }
  return OkStatus();
}

void ComputeSurface(const cv::Mat& templ, const cv::Mat& search, cv::Mat* surface,
                    const Kernel& kernel = GetKernel()) {
  Workspace& ws = GetWorkspace();
  const int tr = templ.rows, tc = templ.cols;
  const int sr = search.rows, sc = search.cols;
  const int out_rows = sr - tr + 1, out_cols = sc - tc + 1;
  const int pairs = (tc + 1) / 2;
  const int lanes = kernel.lanes;
  const int width_padded = (out_cols + lanes - 1) / lanes * lanes;
  // P must hold columns [0, width_padded - 1 + 2 * (pairs - 1) + lanes-1 ...]:
  // the last load starts at width_padded - lanes + 2 (pairs - 1) and spans lanes.
  const std::ptrdiff_t stride = width_padded + 2 * pairs + 1;
  ws.paired.assign(static_cast<std::size_t>(sr) * stride, 0);
  for (int y = 0; y < sr; ++y) {
    const std::uint8_t* s = search.ptr<std::uint8_t>(y);
    std::int32_t* p = ws.paired.data() + y * stride;
    const int n = std::min<std::ptrdiff_t>(sc, stride);
    for (int x = 0; x + 1 < n; ++x) p[x] = s[x] | (s[x + 1] << 16);
    if (n >= 1) p[n - 1] = s[n - 1];  // right neighbour outside: weight pairs with 0
  }
  ws.weights.assign(static_cast<std::size_t>(tr) * pairs, 0);
  std::int64_t sum1 = 0, sq1 = 0;
  for (int r = 0; r < tr; ++r) {
    const std::uint8_t* t = templ.ptr<std::uint8_t>(r);
    for (int c = 0; c < tc; ++c) {
      sum1 += t[c];
      sq1 += static_cast<std::int64_t>(t[c]) * t[c];
    }
    for (int k = 0; k < pairs; ++k) {
      const int lo = t[2 * k];
      const int hi = (2 * k + 1 < tc) ? t[2 * k + 1] : 0;
      ws.weights[r * pairs + k] = lo | (hi << 16);
    }
  }
  const double n = static_cast<double>(tr) * tc;
  const double s1 = static_cast<double>(sum1);
  const double var1 = n * static_cast<double>(sq1) - s1 * s1;  // n Σi1², exact

  ws.cross.assign(static_cast<std::size_t>(width_padded), 0);
  ws.col_sum.assign(static_cast<std::size_t>(sc), 0);
  ws.col_sq.assign(static_cast<std::size_t>(sc), 0);
  std::int32_t* col_sum = ws.col_sum.data();
  std::int32_t* col_sq = ws.col_sq.data();
  // Column sums Σu2, Σu2² of the top swath (Doc 6.5 p.15).
  for (int r = 0; r < tr; ++r) {
    const std::uint8_t* s = search.ptr<std::uint8_t>(r);
    for (int x = 0; x < sc; ++x) {
      col_sum[x] += s[x];
      col_sq[x] += s[x] * s[x];
    }
  }
  surface->create(out_rows, out_cols, CV_64F);
  for (int y = 0; y < out_rows; ++y) {
    kernel.fn(ws.paired.data() + y * stride, stride, ws.weights.data(), tr, pairs, width_padded,
              ws.cross.data());
    double* out = surface->ptr<double>(y);
    // ΣΣu2, ΣΣu2² of the leftmost window, then marched along the row.
    std::int32_t box_sum = 0, box_sq = 0;
    for (int c = 0; c < tc; ++c) {
      box_sum += col_sum[c];
      box_sq += col_sq[c];
    }
    const std::int32_t* cross = ws.cross.data();
    for (int x = 0; x < out_cols; ++x) {
      // All products are below 2^53, so this is exact integer arithmetic.
      const double s2 = box_sum;
      const double num = n * cross[x] - s1 * s2;
      const double den = var1 + (n * box_sq - s2 * s2);
      out[x] = den > 0.0 ? 2.0 * num / den : 0.0;
      if (x + 1 < out_cols) {
        box_sum += col_sum[x + tc] - col_sum[x];
        box_sq += col_sq[x + tc] - col_sq[x];
      }
    }
    // March the column sums down one row.
    if (y + 1 < out_rows) {
      const std::uint8_t* old_row = search.ptr<std::uint8_t>(y);
      const std::uint8_t* new_row = search.ptr<std::uint8_t>(y + tr);
      for (int x = 0; x < sc; ++x) {
        col_sum[x] += new_row[x] - old_row[x];
        col_sq[x] += new_row[x] * new_row[x] - old_row[x] * old_row[x];
      }
    }
  }
}

}  // namespace

const char* NavCorimgKernelName() { return GetKernel().name; }

std::vector<std::string> NavCorimgSupportedKernels() {
  std::vector<std::string> names;
  for (const Kernel& k : SupportedKernels()) names.emplace_back(k.name);
  return names;
}

Status NavCorimgSurfaceWithKernel(const std::string& kernel, const cv::Mat& templ,
                                  const cv::Mat& search, cv::Mat* surface) {
  if (surface == nullptr) return InvalidArgumentError("NavCorimgSurfaceWithKernel: surface is null");
  VO_RETURN_IF_ERROR(CheckInputs(templ, search, 0));
  for (const Kernel& k : SupportedKernels()) {
    if (kernel == k.name) {
      ComputeSurface(templ, search, surface, k);
      return OkStatus();
    }
  }
  std::string known;
  for (const std::string& n : NavCorimgSupportedKernels()) known += (known.empty() ? "" : ", ") + n;
  return InvalidArgumentError("NavCorimgSurfaceWithKernel: kernel '" + kernel +
                              "' is unknown or not supported by this CPU (supported: " + known +
                              ")");
}

Status NavCorimgSurface(const cv::Mat& templ, const cv::Mat& search, cv::Mat* surface) {
  if (surface == nullptr) return InvalidArgumentError("NavCorimgSurface: surface is null");
  VO_RETURN_IF_ERROR(CheckInputs(templ, search, 0));
  ComputeSurface(templ, search, surface);
  return OkStatus();
}

// Subpixel peak (Doc 6.5 p.15). Least-squares fit of
//   f(x, y) = a + b x + c y + A x² + B y² + C x y
// to the 3x3 scores around the best integer score, x, y in {-1, 0, 1}. With
// S0 = Σf, Sxx = Σx²f, Syy = Σy²f the normal equations give (derived, the slide's
// equations are not in the extracted text):
//   b = Σxf / 6, c = Σyf / 6, C = Σxyf / 4,
//   A = Sxx/2 − S0/3, B = Syy/2 − S0/3, a = (5 S0 − 3 Sxx − 3 Syy) / 9.
// Stationary point: H d = −(b, c) with H = [2A C; C 2B].
//
// Covariance (derived here; the slide only names [2A C; C 2B]). For a template
// f + n1 against f(· + d) + n2 with white noise of variance σ² per pixel,
// V = Σ i² and G = Σ ∇f ∇fᵀ, the score is s(d) ≈ (1 − nσ²/V)(1 − dᵀ G d / 2V), so
// the peak deficit is 1 − s ≈ nσ²/V and the curvature −H ≈ G / V. The
// correlation peak has the least-squares error Cov = 2σ² G^-1 (noise in both
// images), hence
//   Sigma = 2 (1 − s) / n · (−H)^-1,
// times kParabolaCalibration = 2 (measured, below) and options.covariance_scale,
// with 1 − s floored at min_residual. When the Lucas-Kanade refinement ran, its
// own Gauss-Newton covariance (RefineLucasKanade) replaces this model. A sharper (larger −H), higher (smaller 1 − s) peak is more certain.
//
// Deviation from the slide (measured, see the test): the quadratic is fitted not
// to s but to z = 1 − D (1 − s) / D(0), i.e. to the zero-mean SSD Σ(i1 − i2)² =
// D (1 − s) with D = Σi1² + Σi2² the per-position denominator, rescaled to score
// units. D changes with the position (the search window's variance has a
// gradient g), which adds an odd term to s(d) ≈ 1 − q(d)(1 − g·d / 2D) and biases
// the parabola's vertex by about g / 4D px — 0.09 px on 11x11 patches of smooth
// texture, above the 0.05 px budget. The SSD has no such term. z equals s at the
// best integer position and has the same curvature there, so the covariance
// model below is unchanged. Without the search image (NavCorimgPeak) s is fitted.
namespace {

// The parabola's covariance model (first-order, factor 1) is too small by 2x
// in the measured calibration: the 3x3 fit at 1 px spacing underestimates the
// error of its own vertex (tests/correlation/nav_corimg_test.cpp, refine 0:
// mean NEES/2 0.76 / 0.89 at 5 / 10 DN with this factor).
constexpr double kParabolaCalibration = 2.0;

void PeakImpl(const cv::Mat& surface, int template_rows, int template_cols,
              const NavCorimgOptions& options, const cv::Mat* templ, const cv::Mat* search,
              double templ_var, CorrelationResult* result) {
  *result = CorrelationResult();
  if (surface.empty() || surface.type() != CV_64F) {
    result->reason = "empty or non-CV_64F score surface";
    return;
  }
  int bx = 0, by = 0;
  double best = -std::numeric_limits<double>::infinity();
  for (int y = 0; y < surface.rows; ++y) {
    const double* row = surface.ptr<double>(y);
    for (int x = 0; x < surface.cols; ++x) {
      if (row[x] > best) {
        best = row[x];
        bx = x;
        by = y;
      }
    }
  }
  result->best_integer = Eigen::Vector2i(bx, by);
  result->best_integer_score = best;
  result->score = best;
  result->offset = Eigen::Vector2d(bx + template_cols / 2, by + template_rows / 2);
  if (!std::isfinite(best)) {
    result->reason = "no finite score";
    return;
  }
  // Ties first (a flat or ridge surface is reported as such even when its
  // first maximum happens to lie on the border), then the border itself.
  for (int j = -1; j <= 1; ++j) {
    for (int i = -1; i <= 1; ++i) {
      const int x = bx + i, y = by + j;
      if ((i == 0 && j == 0) || x < 0 || y < 0 || x >= surface.cols || y >= surface.rows) continue;
      if (surface.at<double>(y, x) >= best) {
        result->reason = "ridge or plateau: a neighbour ties or beats the best score";
        return;
      }
    }
  }
  if (bx == 0 || by == 0 || bx == surface.cols - 1 || by == surface.rows - 1) {
    result->reason = "peak on the border of the search window";
    return;
  }
  double f[3][3];
  for (int j = -1; j <= 1; ++j) {
    for (int i = -1; i <= 1; ++i) f[j + 1][i + 1] = surface.at<double>(by + j, bx + i);
  }
  if (search != nullptr) {
    // D = Σi1² + Σi2² at the 9 positions, directly (9 n operations).
    double D[3][3];
    const double n = static_cast<double>(template_rows) * template_cols;
    for (int j = -1; j <= 1; ++j) {
      for (int i = -1; i <= 1; ++i) {
        std::int64_t sum = 0, sq = 0;
        for (int r = 0; r < template_rows; ++r) {
          const std::uint8_t* row = search->ptr<std::uint8_t>(by + j + r) + bx + i;
          for (int c = 0; c < template_cols; ++c) {
            sum += row[c];
            sq += row[c] * row[c];
          }
        }
        const double s2 = static_cast<double>(sum);
        D[j + 1][i + 1] = templ_var + (static_cast<double>(sq) - s2 * s2 / n);
      }
    }
    if (D[1][1] > 0.0) {
      for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) f[j][i] = 1.0 - D[j][i] * (1.0 - f[j][i]) / D[1][1];
      }
    }
  }
  double s0 = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (int j = -1; j <= 1; ++j) {
    for (int i = -1; i <= 1; ++i) {
      const double v = f[j + 1][i + 1];
      s0 += v;
      sx += i * v;
      sy += j * v;
      sxx += i * i * v;
      syy += j * j * v;
      sxy += i * j * v;
    }
  }
  const double b = sx / 6.0, c = sy / 6.0, C = sxy / 4.0;
  const double A = sxx / 2.0 - s0 / 3.0, B = syy / 2.0 - s0 / 3.0;
  const double a = (5.0 * s0 - 3.0 * sxx - 3.0 * syy) / 9.0;
  Eigen::Matrix2d H;
  H << 2.0 * A, C, C, 2.0 * B;
  const double det = H.determinant();
  if (!(H(0, 0) < 0.0 && H(1, 1) < 0.0 && det > 0.0)) {
    result->reason = "fitted quadratic has no maximum (not negative definite)";
    return;
  }
  const Eigen::Vector2d d = -H.inverse() * Eigen::Vector2d(b, c);
  if (!(std::abs(d.x()) <= 1.0 && std::abs(d.y()) <= 1.0)) {
    result->reason = "subpixel peak moved more than 1 px";
    return;
  }
  Eigen::Vector2d dd = d;
  bool refined = false;
  internal::LucasKanadeResult lk;
  if (search != nullptr && templ != nullptr && options.refine_iterations > 0 &&
      internal::RefineLucasKanade(*templ, *search, Eigen::Vector2d(bx, by) + d,
                                  options.refine_iterations, &lk)) {
    const Eigen::Vector2d moved = lk.p - Eigen::Vector2d(bx, by);
    if (std::abs(moved.x()) <= 1.0 && std::abs(moved.y()) <= 1.0) {
      dd = moved;
      refined = true;
    }
  }
  result->offset += dd;
  // The fitted quadratic evaluated at the final offset.
  result->score = a + b * dd.x() + c * dd.y() + A * dd.x() * dd.x() + B * dd.y() * dd.y() +
                  C * dd.x() * dd.y();
  if (refined) {
    result->covariance = options.covariance_scale * lk.covariance;
  } else {
    const double n = static_cast<double>(template_rows) * template_cols;
    const double residual = std::max(1.0 - result->score, options.min_residual);
    result->covariance = options.covariance_scale * kParabolaCalibration * 2.0 * residual / n *
                         (-H).inverse();
  }
  result->information = result->covariance.inverse();
  if (!result->covariance.allFinite() || !result->information.allFinite()) {
    result->reason = "covariance is not finite";
    return;
  }
  result->ok = true;
}
}  // namespace

void NavCorimgPeak(const cv::Mat& surface, int template_rows, int template_cols,
                   const NavCorimgOptions& options, CorrelationResult* result) {
  PeakImpl(surface, template_rows, template_cols, options, nullptr, nullptr, 0.0, result);
}

Status NavCorimg(const cv::Mat& templ, const cv::Mat& search, CorrelationResult* result,
                 cv::Mat* surface, const NavCorimgOptions& options) {
  if (result == nullptr) return InvalidArgumentError("NavCorimg: result is null");
  *result = CorrelationResult();
  VO_RETURN_IF_ERROR(options.Validate());
  VO_RETURN_IF_ERROR(CheckInputs(templ, search, 2));
  cv::Mat local;
  cv::Mat* s = surface != nullptr ? surface : &local;
  ComputeSurface(templ, search, s);
  double sum1 = 0, sq1 = 0;
  for (int r = 0; r < templ.rows; ++r) {
    const std::uint8_t* t = templ.ptr<std::uint8_t>(r);
    for (int c = 0; c < templ.cols; ++c) {
      sum1 += t[c];
      sq1 += static_cast<double>(t[c]) * t[c];
    }
  }
  const double templ_var = sq1 - sum1 * sum1 / (static_cast<double>(templ.rows) * templ.cols);
  PeakImpl(*s, templ.rows, templ.cols, options, &templ, &search, templ_var, result);
  return OkStatus();
}

}  // namespace vo
