// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "detector/gaussian_u8.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "core/cpu_dispatch.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace vo {
namespace internal {
namespace {

void CvBlur(const cv::Mat& src, cv::Mat* dst, int k, double sigma) {
  cv::GaussianBlur(src, *dst, cv::Size(k, k), sigma, sigma, cv::BORDER_REFLECT_101);
}

// OpenCV's taps, read from its response to a vertical line of 255 in a
// k x 3k image: out(x) = round(255 w_x 256 / 2^16) = round(w_x - w_x / 256),
// which is w_x for every tap up to 128; a larger tap reads one less, and the
// sum then misses 256. Empty when the taps do not sum to 256.
std::vector<std::uint16_t> ReadTaps(int k, double sigma) {
  cv::Mat line(k, 3 * k, CV_8U, cv::Scalar(0));
  line.col(k + k / 2).setTo(255);
  cv::Mat out;
  CvBlur(line, &out, k, sigma);
  std::vector<std::uint16_t> w(static_cast<std::size_t>(k));
  int sum = 0;
  for (int i = 0; i < k; ++i) {
    w[static_cast<std::size_t>(i)] = out.at<std::uint8_t>(k / 2, k + i);
    sum += w[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i < k / 2; ++i) {  // the symmetric form below needs symmetric taps
    if (w[static_cast<std::size_t>(i)] != w[static_cast<std::size_t>(k - 1 - i)]) return {};
  }
  return sum == 256 ? w : std::vector<std::uint16_t>();
}

constexpr int kBlurColSlack = 64;

// BORDER_REFLECT_101 index of p in [0, n), n >= 1.
int Reflect101(int p, int n) {
  if (n == 1) return 0;
  while (p < 0 || p >= n) {
    if (p < 0) p = -p;
    if (p >= n) p = 2 * n - 2 - p;
  }
  return p;
}

// The column sums' borders: c[-r .. 0) and c[w .. w + r) reflected from
// c[0 .. w) (BORDER_REFLECT_101).
inline __attribute__((always_inline)) void ReflectBorders(int r, int w, std::uint16_t* c) {
  for (int i = 1; i <= r; ++i) {
    c[-i] = c[Reflect101(-i, w)];
    c[w - 1 + i] = c[Reflect101(w - 1 + i, w)];
  }
}

// The vertical sum of the 2r + 1 source rows into col[r .. r + w) (exact in
// 16 bits: <= 255 * 256), its borders reflected into col[0 .. r) and
// col[r + w .. w + 2r).
inline __attribute__((always_inline)) void VerticalPass(const std::uint8_t* const* rows,
                                                        const std::uint16_t* taps, int r, int w,
                                                        std::uint16_t* col) {
  std::uint16_t* __restrict c = col + r;
  {
    const std::uint8_t* __restrict m = rows[r];
    const std::uint16_t t = taps[r];
    for (int x = 0; x < w; ++x) c[x] = static_cast<std::uint16_t>(t * m[x]);
  }
  for (int j = 0; j < r; ++j) {
    const std::uint8_t* __restrict a = rows[j];
    const std::uint8_t* __restrict b = rows[2 * r - j];
    const std::uint16_t t = taps[j];
    for (int x = 0; x < w; ++x) {
      c[x] = static_cast<std::uint16_t>(c[x] + t * static_cast<std::uint16_t>(a[x] + b[x]));
    }
  }
  ReflectBorders(r, w, c);
}

// The two passes over one output row: VerticalPass, then the horizontal sum
// into 32 bits and the final rounding. Integer arithmetic only, so every
// build gives the same bytes.
inline __attribute__((always_inline)) void BlurRowBody(const std::uint8_t* const* rows,
                                                       const std::uint16_t* taps, int r, int w,
                                                       std::uint16_t* col, std::uint32_t* acc,
                                                       std::uint8_t* out) {
  VerticalPass(rows, taps, r, w, col);
  const std::uint16_t* __restrict c = col + r;
  std::uint32_t* __restrict s = acc;
  {
    const std::uint32_t t = taps[r];
    for (int x = 0; x < w; ++x) s[x] = t * c[x];
  }
  for (int i = 1; i <= r; ++i) {
    const std::uint16_t* __restrict lo = c - i;
    const std::uint16_t* __restrict hi = c + i;
    const std::uint32_t t = taps[r - i];
    for (int x = 0; x < w; ++x) s[x] += t * (static_cast<std::uint32_t>(lo[x]) + hi[x]);
  }
  std::uint8_t* __restrict o = out;
  for (int x = 0; x < w; ++x) {
    const std::uint32_t v = (s[x] + 0x8000u) >> 16;
    o[x] = static_cast<std::uint8_t>(v > 255u ? 255u : v);
  }
}

using BlurRowFn = void (*)(const std::uint8_t* const*, const std::uint16_t*, int, int,
                           std::uint16_t*, std::uint32_t*, std::uint8_t*);

void BlurRowPortable(const std::uint8_t* const* rows, const std::uint16_t* taps, int r, int w,
                     std::uint16_t* col, std::uint32_t* acc, std::uint8_t* out) {
  BlurRowBody(rows, taps, r, w, col, acc, out);
}

// An AVX2 build of the same loops, chosen at the first call when the CPU has
// it (a function pointer, not target_clones' ifunc, whose resolver runs
// before the sanitizer runtimes start: google/sanitizers#342).
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("avx2"))) void BlurRowAvx2(const std::uint8_t* const* rows,
                                                  const std::uint16_t* taps, int r, int w,
                                                  std::uint16_t* col, std::uint32_t* acc,
                                                  std::uint8_t* out) {
  BlurRowBody(rows, taps, r, w, col, acc, out);
}

// And an AVX-512 (BW) build (issue 17, sessions 18-19): the vertical pass as
// the others, the horizontal one with vpmaddwd, which multiplies adjacent
// 16-bit pairs and adds each pair into 32 bits: with c' = c - 2^15 (signed
// 16-bit), sum_m t_m c(y - r + m) = sum over tap pairs (t_2q, t_2q+1) of
// madd(c' at y - r + 2q, pair) + 2^15 * 256, where a vector loaded at y - r +
// 2q holds the pairs of the outputs y, y + 2, ...: even and odd outputs are
// two sets of r + 1 pair products (the last pair's second tap 0), then
// interleaved. Exact integer arithmetic: the same bytes as the others. `col`
// holds w + 2r + kBlurColSlack values.
// GCC 12 warns inside its own AVX-512 intrinsics (their undefined pass-through
// operands: GCC PR105593); the code here initialises everything it uses.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// 32 bytes at p as 16-bit values.
__attribute__((target("avx512f,avx512bw"), always_inline)) inline __m512i Widen32(
    const std::uint8_t* p) {
  return _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
}

// VerticalPass with every value's top bit flipped (c' = c ^ 0x8000, the
// signed form the horizontal pass below takes), the interior 32 pixels at a
// time: the same 16-bit sums (they wrap as VerticalPass's casts do, and the
// true sum <= 255 * 256 fits), each pixel's rows read once instead of once
// per tap pair (session 21).
__attribute__((target("avx512f,avx512bw"))) void VerticalPassSignedAvx512(
    const std::uint8_t* const* rows, const std::uint16_t* taps, int r, int w,
    std::uint16_t* col) {
  std::uint16_t* c = col + r;
  const __m512i flip = _mm512_set1_epi16(static_cast<short>(0x8000));
  const __m512i mid = _mm512_set1_epi16(static_cast<short>(taps[r]));
  int x = 0;
  for (; x + 32 <= w; x += 32) {
    __m512i s = _mm512_mullo_epi16(Widen32(rows[r] + x), mid);
    for (int j = 0; j < r; ++j) {
      const __m512i pair = _mm512_add_epi16(Widen32(rows[j] + x), Widen32(rows[2 * r - j] + x));
      s = _mm512_add_epi16(s, _mm512_mullo_epi16(pair, _mm512_set1_epi16(static_cast<short>(taps[j]))));
    }
    _mm512_storeu_si512(c + x, _mm512_xor_si512(s, flip));
  }
  for (; x < w; ++x) {  // the tail, VerticalPass's sum in scalar
    std::uint32_t v = static_cast<std::uint32_t>(taps[r]) * rows[r][x];
    for (int j = 0; j < r; ++j) v += static_cast<std::uint32_t>(taps[j]) * (rows[j][x] + rows[2 * r - j][x]);
    c[x] = static_cast<std::uint16_t>(v ^ 0x8000u);
  }
  ReflectBorders(r, w, c);
}

__attribute__((target("avx512f,avx512bw"))) void BlurRowAvx512(const std::uint8_t* const* rows,
                                                                const std::uint16_t* taps, int r,
                                                                int w, std::uint16_t* col,
                                                                std::uint32_t* acc,
                                                                std::uint8_t* out) {
  (void)acc;
  VerticalPassSignedAvx512(rows, taps, r, w, col);
  __m512i pair[32];
  for (int q = 0; q <= r; ++q) {
    const std::uint32_t lo = taps[2 * q];
    const std::uint32_t hi = 2 * q + 1 <= 2 * r ? taps[2 * q + 1] : 0u;
    pair[q] = _mm512_set1_epi32(static_cast<int>(lo | (hi << 16)));
  }
  const __m512i bias = _mm512_set1_epi32(32768 * 256 + 32768);
  int x0 = 0;
  for (; x0 + 32 <= w; x0 += 32) {
    __m512i even = bias, odd = bias;
    for (int q = 0; q <= r; ++q) {
      const __m512i a = _mm512_loadu_si512(col + x0 + 2 * q);
      const __m512i b = _mm512_loadu_si512(col + x0 + 2 * q + 1);
      even = _mm512_add_epi32(even, _mm512_madd_epi16(a, pair[q]));
      odd = _mm512_add_epi32(odd, _mm512_madd_epi16(b, pair[q]));
    }
    even = _mm512_srai_epi32(even, 16);
    odd = _mm512_srai_epi32(odd, 16);
    const __m512i both = _mm512_or_si512(even, _mm512_slli_epi32(odd, 16));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x0), _mm512_cvtepi16_epi8(both));
  }
  for (int x = x0; x < w; ++x) {  // the tail, the same sum in scalar
    std::uint32_t s = 0;
    for (int m = 0; m <= 2 * r; ++m) {
      s += taps[m] * static_cast<std::uint32_t>(col[x + m] ^ 0x8000u);
    }
    const std::uint32_t v = (s + 0x8000u) >> 16;
    out[x] = static_cast<std::uint8_t>(v > 255u ? 255u : v);
  }
}
#pragma GCC diagnostic pop

BlurRowFn PickBlurRow() {
  if (CpuHasAvx512bw()) return &BlurRowAvx512;
  return CpuHasAvx2() ? &BlurRowAvx2 : &BlurRowPortable;
}
#else
BlurRowFn PickBlurRow() { return &BlurRowPortable; }
#endif

void BlurRow(const std::uint8_t* const* rows, const std::uint16_t* taps, int r, int w,
             std::uint16_t* col, std::uint32_t* acc, std::uint8_t* out) {
  static const BlurRowFn fn = PickBlurRow();
  fn(rows, taps, r, w, col, acc, out);
}

}  // namespace

GaussianBlurU8::GaussianBlurU8(int ksize, double sigma) : ksize_(ksize), sigma_(sigma) {
  if (ksize < 3 || ksize % 2 == 0 || ksize > 63 || !(sigma > 0.0 && std::isfinite(sigma))) return;
  taps_ = ReadTaps(ksize, sigma);
  if (taps_.empty()) return;
  // Self-check on noise and edges, every byte equal to OpenCV's, at widths
  // below and above OpenCV's vector blocks (and a kitti-06 width): a
  // difference anywhere leaves every call to OpenCV.
  exact_ = true;
  cv::RNG rng(20261220);
  for (const cv::Size size : {cv::Size(3 * ksize + 5, 2 * ksize + 7), cv::Size(300 + ksize, 40),
                              cv::Size(1241, 2 * ksize + 3)}) {
    cv::Mat test(size, CV_8U);
    rng.fill(test, cv::RNG::UNIFORM, 0, 256);
    test(cv::Rect(0, 0, test.cols / 2, test.rows / 3)).setTo(255);
    test(cv::Rect(test.cols / 2, test.rows / 2, test.cols / 4, test.rows / 2)).setTo(0);
    cv::Mat a, b;
    CvBlur(test, &a, ksize_, sigma_);
    ApplyOwn(test, &b);
    if (cv::countNonZero(a != b) != 0) exact_ = false;
  }
}

const GaussianBlurU8& GaussianBlurU8::For(int ksize, double sigma) {
  static std::mutex mu;
  static std::map<std::pair<int, double>, std::unique_ptr<GaussianBlurU8>> kernels;
  const std::lock_guard<std::mutex> lock(mu);
  // A NaN would break the map's ordering: every non-positive-number sigma
  // shares one key (its kernel is not exact: the constructor checks sigma).
  const double key = sigma > 0.0 && std::isfinite(sigma) ? sigma : -1.0;
  std::unique_ptr<GaussianBlurU8>& k = kernels[{ksize, key}];
  if (!k) k = std::make_unique<GaussianBlurU8>(ksize, sigma);
  return *k;
}

void GaussianBlurU8::Apply(const cv::Mat& src, cv::Mat* dst) const {
  if (dst == nullptr) return;
  // A submatrix: OpenCV reads the parent's pixels beyond the ROI instead of
  // reflecting, so it is left to OpenCV.
  if (exact_ && src.type() == CV_8UC1 && !src.isSubmatrix() && src.rows >= ksize_ &&
      src.cols >= ksize_ && dst->data != src.data) {
    ApplyOwn(src, dst);
  } else {
    CvBlur(src, dst, ksize_, sigma_);
  }
}

void GaussianBlurU8::ApplyOwn(const cv::Mat& src, cv::Mat* dst) const {
  const int r = ksize_ / 2, w = src.cols, h = src.rows;
  dst->create(h, w, CV_8UC1);
  // Zeroed slack: the AVX-512 build's last loads of a row reach 2 values
  // past w + 2r (the multipliers there are 0).
  std::vector<std::uint16_t> col(static_cast<std::size_t>(w + 2 * r + kBlurColSlack), 0);
  std::vector<std::uint32_t> acc(static_cast<std::size_t>(w));
  std::vector<const std::uint8_t*> rows(static_cast<std::size_t>(ksize_));
  for (int y = 0; y < h; ++y) {
    for (int j = 0; j < ksize_; ++j) {
      rows[static_cast<std::size_t>(j)] = src.ptr<std::uint8_t>(Reflect101(y + j - r, h));
    }
    BlurRow(rows.data(), taps_.data(), r, w, col.data(), acc.data(), dst->ptr<std::uint8_t>(y));
  }
}

}  // namespace internal
}  // namespace vo
