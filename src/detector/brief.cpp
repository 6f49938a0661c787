// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// BRIEF (Calonder et al. 2010; Johansson 3.5.1). Our own implementation:
// * pattern: Calonder's "G II" sampling, both points i.i.d. isotropic Gaussian
//   around the centre with sigma = S/5, clipped to the patch; drawn from
//   std::mt19937 with our own uniform/Box-Muller transforms so the pattern is
//   identical on every standard library (std::normal_distribution is not);
// * smoothing: Gaussian, sigma 2 px by default (Calonder's choice), done once
//   per image, which makes each test robust to pixel noise;
// * bit i = smoothed(p1_i) < smoothed(p2_i), packed LSB first into 32 bytes.
#include "vo/descriptor/brief.h"

#include "detector/gaussian_u8.h"

#include <cmath>
#include <cstring>
#include <random>

#include <opencv2/imgproc.hpp>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace vo {
namespace {

// Uniform double in (0, 1) from two 32-bit mt19937 words (53 bits).
double Uniform01(std::mt19937* rng) {
  const std::uint64_t a = (*rng)() >> 5;  // 27 bits
  const std::uint64_t b = (*rng)() >> 6;  // 26 bits
  return (static_cast<double>(a * 67108864ULL + b) + 0.5) / 9007199254740992.0;
}

double Gaussian(std::mt19937* rng) {  // Box-Muller, one value per call
  const double u1 = Uniform01(rng), u2 = Uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace

StatusOr<BriefExtractor> BriefExtractor::Create(const BriefOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  BriefExtractor e;
  e.options_ = options;
  const int S = options.patch_size;
  // Offsets in [-(S/2 - 1), S/2 - 1]: the patch is S x S (S even: one column
  // short on one side, immaterial).
  const int lim = S / 2 - 1;
  std::mt19937 rng(static_cast<std::uint32_t>(options.seed));
  const double sigma = S / 5.0;
  auto draw = [&]() {
    const int o = static_cast<int>(std::lround(Gaussian(&rng) * sigma));
    return std::max(-lim, std::min(lim, o));
  };
  e.pattern_.reserve(8 * kBriefBytes);
  while (static_cast<int>(e.pattern_.size()) < 8 * kBriefBytes) {
    Test t{draw(), draw(), draw(), draw()};
    if (t.du1 == t.du2 && t.dv1 == t.dv2) continue;  // a test against itself is constant
    e.pattern_.push_back(t);
  }
  // The patch must fit, plus the Gaussian support is handled by Smooth() on
  // the whole image (border replicated there), so only the test offsets count.
  e.half_ = lim + 1;
  return e;
}

Status BriefExtractor::Smooth(const cv::Mat& image, cv::Mat* smoothed) const {
  if (smoothed == nullptr) return InvalidArgumentError("BriefExtractor::Smooth: out is null");
  if (image.empty() || image.type() != CV_8UC1) {
    return InvalidArgumentError("BriefExtractor::Smooth: expected a non-empty CV_8UC1 image");
  }
  try {
    if (options_.smoothing_sigma > 0.0) {
      const int k = 2 * static_cast<int>(std::ceil(3.0 * options_.smoothing_sigma)) + 1;
      // cv::GaussianBlur(..., BORDER_REFLECT_101) byte for byte, faster
      // (detector/gaussian_u8.h).
      internal::GaussianBlurU8::For(k, options_.smoothing_sigma).Apply(image, smoothed);
    } else {
      image.copyTo(*smoothed);
    }
  } catch (const cv::Exception& e) {
    return InternalError(std::string("BriefExtractor::Smooth: ") + e.what());
  }
  return OkStatus();
}

namespace {

// Byte offsets of each test's two samples from the patch centre in an image
// whose rows are `step` bytes apart (computed once per image, not per test).
void PatternOffsets(const std::vector<BriefExtractor::Test>& pattern, std::ptrdiff_t step,
                    std::ptrdiff_t* offsets) {
  for (std::size_t k = 0; k < pattern.size(); ++k) {
    offsets[2 * k] = pattern[k].dv1 * step + pattern[k].du1;
    offsets[2 * k + 1] = pattern[k].dv2 * step + pattern[k].du2;
  }
}

// The patch centre of the rounded (u, v), or false when the patch would read
// outside the image.
bool PatchCentre(const cv::Mat& smoothed, double u, double v, int lim, const std::uint8_t** c) {
  if (!std::isfinite(u) || !std::isfinite(v)) return false;
  const long cu = std::lround(u), cv_ = std::lround(v);
  if (cu - lim < 0 || cv_ - lim < 0 || cu + lim >= smoothed.cols || cv_ + lim >= smoothed.rows) {
    return false;
  }
  *c = smoothed.ptr<std::uint8_t>(static_cast<int>(cv_)) + cu;
  return true;
}

// bit i = smoothed(p1_i) < smoothed(p2_i), LSB first.
void DescribeAt(const std::uint8_t* c, const std::ptrdiff_t* offsets,
                std::uint8_t out[kBriefBytes]) {
  for (int byte = 0; byte < kBriefBytes; ++byte) {
    std::uint8_t bits = 0;
    const std::ptrdiff_t* o = offsets + 16 * byte;
    for (int bit = 0; bit < 8; ++bit) {
      bits |= static_cast<std::uint8_t>((c[o[2 * bit]] < c[o[2 * bit + 1]]) << bit);
    }
    out[byte] = bits;
  }
}

}  // namespace

bool BriefExtractor::DescribeSmoothed(const cv::Mat& smoothed, double u, double v,
                                      std::uint8_t out[kBriefBytes]) const {
  const std::uint8_t* c = nullptr;
  if (!PatchCentre(smoothed, u, v, half_ - 1, &c)) return false;
  std::ptrdiff_t offsets[16 * kBriefBytes];
  PatternOffsets(pattern_, static_cast<std::ptrdiff_t>(smoothed.step[0]), offsets);
  DescribeAt(c, offsets, out);
  return true;
}

Status BriefExtractor::Compute(const cv::Mat& image, std::vector<Feature2D>* features,
                               cv::Mat* descriptors) const {
  cv::Mat smoothed;
  return Compute(image, features, descriptors, &smoothed);
}

Status BriefExtractor::Compute(const cv::Mat& image, std::vector<Feature2D>* features,
                               cv::Mat* descriptors, cv::Mat* scratch) const {
  if (features == nullptr || descriptors == nullptr || scratch == nullptr) {
    return InvalidArgumentError("BriefExtractor::Compute: null output");
  }
  VO_RETURN_IF_ERROR(Smooth(image, scratch));
  const cv::Mat& smoothed = *scratch;
  std::ptrdiff_t offsets[16 * kBriefBytes];
  PatternOffsets(pattern_, static_cast<std::ptrdiff_t>(smoothed.step[0]), offsets);
  cv::Mat desc(static_cast<int>(features->size()), kBriefBytes, CV_8U);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < features->size(); ++i) {
    const Feature2D& f = (*features)[i];
    const std::uint8_t* c = nullptr;
    if (!PatchCentre(smoothed, f.uv.x(), f.uv.y(), half_ - 1, &c)) continue;
    DescribeAt(c, offsets, desc.ptr<std::uint8_t>(static_cast<int>(kept)));
    (*features)[kept++] = f;
  }
  features->resize(kept);
  *descriptors = kept > 0 ? desc.rowRange(0, static_cast<int>(kept)).clone() : cv::Mat();
  if (kept == 0) *descriptors = cv::Mat(0, kBriefBytes, CV_8U);
  return OkStatus();
}

int HammingDistance(const std::uint8_t* a, const std::uint8_t* b) {
  int d = 0;
  HammingDistances(a, &b, 1, &d);
  return d;
}

namespace {

// The distances of one query to n rows (256 bits each).
inline __attribute__((always_inline)) void HammingDistancesBody(
    const std::uint8_t* query, const std::uint8_t* const* rows, int n, int* out) {
  std::uint64_t q[4];
  std::memcpy(q, query, sizeof(q));
  for (int k = 0; k < n; ++k) {
    std::uint64_t y[4];
    std::memcpy(y, rows[k], sizeof(y));
    out[k] = __builtin_popcountll(q[0] ^ y[0]) + __builtin_popcountll(q[1] ^ y[1]) +
             __builtin_popcountll(q[2] ^ y[2]) + __builtin_popcountll(q[3] ^ y[3]);
  }
}

using HammingFn = void (*)(const std::uint8_t*, const std::uint8_t* const*, int, int*);

void HammingDistancesPortable(const std::uint8_t* query, const std::uint8_t* const* rows, int n,
                              int* out) {
  HammingDistancesBody(query, rows, n, out);
}

// The portable x86-64 baseline has no POPCNT instruction, so the compiler
// emits a bit-twiddling popcount; a POPCNT build of the same loop is chosen
// at the first call when the CPU has it (a function pointer, not an ifunc:
// an ifunc resolver runs before the sanitizer runtimes start and crashed the
// ThreadSanitizer test builds, google/sanitizers#342). Same result either way.
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target("popcnt"))) void HammingDistancesPopcnt(const std::uint8_t* query,
                                                               const std::uint8_t* const* rows,
                                                               int n, int* out) {
  HammingDistancesBody(query, rows, n, out);
}

// And an AVX-512 VPOPCNTDQ build (issue 17, session 20): four rows per step,
// two in each 512-bit register, each row's four 64-bit popcounts summed by an
// unpack-and-add and a lane swap-and-add. Integer counts: the same distances.
// GCC 12 warns inside its own AVX-512 intrinsics (their undefined pass-through
// operands: GCC PR105593); the code here initialises what it uses.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
// The 64-bit popcounts of rows a and b xor q (q: the query in both halves).
__attribute__((always_inline, target("avx512f,avx512vpopcntdq"))) inline __m512i PairCounts(
    const std::uint8_t* a, const std::uint8_t* b, __m512i q) {
  const __m256i lo = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a));
  const __m256i hi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b));
  const __m512i both = _mm512_inserti64x4(_mm512_castsi256_si512(lo), hi, 1);
  return _mm512_popcnt_epi64(_mm512_xor_si512(both, q));
}

__attribute__((target("avx512f,avx512vpopcntdq"))) void HammingDistancesAvx512(
    const std::uint8_t* query, const std::uint8_t* const* rows, int n, int* out) {
  const __m256i q256 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(query));
  const __m512i q = _mm512_inserti64x4(_mm512_castsi256_si512(q256), q256, 1);
  // Words (row, word): a = (k, 0-3), (k+1, 0-3); b = (k+2, 0-3), (k+3, 0-3).
  const __m512i order = _mm512_setr_epi64(0, 4, 1, 5, 0, 0, 0, 0);
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    const __m512i a = PairCounts(rows[k], rows[k + 1], q);
    const __m512i b = PairCounts(rows[k + 2], rows[k + 3], q);
    // 128-bit lane i holds [a's words 2i + (2i+1), b's words 2i + (2i+1)].
    const __m512i s = _mm512_add_epi64(_mm512_unpacklo_epi64(a, b), _mm512_unpackhi_epi64(a, b));
    // Lanes 0 + 1 and 2 + 3: qwords 0, 1, 4, 5 are rows k, k+2, k+1, k+3.
    const __m512i t = _mm512_add_epi64(s, _mm512_shuffle_i64x2(s, s, _MM_SHUFFLE(2, 3, 0, 1)));
    const __m256i d = _mm512_cvtepi64_epi32(_mm512_permutexvar_epi64(order, t));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + k), _mm256_castsi256_si128(d));
  }
  // The scalar rest with the upper register state cleared (GCC 12 emits the
  // call as a tail jump without vzeroupper: warp_residuals.cpp).
  _mm256_zeroupper();
  HammingDistancesPopcnt(query, rows + k, n - k, out + k);
}
#pragma GCC diagnostic pop

HammingFn PickHamming() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vpopcntdq")) {
    return &HammingDistancesAvx512;
  }
  return __builtin_cpu_supports("popcnt") ? &HammingDistancesPopcnt : &HammingDistancesPortable;
}
#else
HammingFn PickHamming() { return &HammingDistancesPortable; }
#endif

}  // namespace

void HammingDistances(const std::uint8_t* query, const std::uint8_t* const* rows, int n,
                      int* out) {
  static const HammingFn fn = PickHamming();
  fn(query, rows, n, out);
}

}  // namespace vo
