// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "detector/fast9.h"

#include <algorithm>
#include <cstdint>
#include <mutex>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/cpu_dispatch.h"

#if VO_HAVE_AVX2_DISPATCH
#include <immintrin.h>
#endif

namespace vo {
namespace internal {
namespace {

// The Bresenham circle of radius 3, clockwise from the top; any circular
// order gives the same arcs.
constexpr int kDx[16] = {0, 1, 2, 3, 3, 3, 2, 1, 0, -1, -2, -3, -3, -3, -2, -1};
constexpr int kDy[16] = {-3, -3, -2, -1, 0, 1, 2, 3, 3, 3, 2, 1, 0, -1, -2, -3};
constexpr int kArc = 9;

// rows[0..6] are the image rows y - 3 .. y + 3; out[x] = M at (x, y) for x in
// [3, cols - 3) (the caller zeroes the rest).
using StrengthRowFn = void (*)(const std::uint8_t* const* rows, int cols, std::uint8_t* out);
// above, centre, below are the M rows y - 1, y, y + 1; out[x] = P at (x, y)
// for x in [3, cols - 3).
using PeakRowFn = void (*)(const std::uint8_t* above, const std::uint8_t* centre,
                           const std::uint8_t* below, int cols, std::uint8_t* out);
// Writes the x in [x0, x1) with row[x] > floor (floor < 255) to xs, returns
// how many (xs holds x1 - x0).
using ScanRowFn = int (*)(const std::uint8_t* row, int x0, int x1, int floor, int* xs);

struct Builds {
  StrengthRowFn strength;
  PeakRowFn peak;
  ScanRowFn scan;
};

// The strongest 9-arc of the 16 differences e (each >= 0).
int ArcStrength(const int* e) {
  int best = 0;
  for (int k = 0; k < 16; ++k) {
    int m = 255;
    for (int j = 0; j < kArc; ++j) m = std::min(m, e[(k + j) & 15]);
    best = std::max(best, m);
  }
  return best;
}

std::uint8_t StrengthAt(const std::uint8_t* const* rows, int x) {
  const int v = rows[3][x];
  int brighter[16], darker[16];
  for (int k = 0; k < 16; ++k) {
    const int c = rows[3 + kDy[k]][x + kDx[k]];
    brighter[k] = std::max(c - v, 0);
    darker[k] = std::max(v - c, 0);
  }
  return static_cast<std::uint8_t>(std::max(ArcStrength(brighter), ArcStrength(darker)));
}

void StrengthRowPortable(const std::uint8_t* const* rows, int cols, std::uint8_t* out) {
  for (int x = 3; x < cols - 3; ++x) out[x] = StrengthAt(rows, x);
}

// The peak test written once: the vector builds below compile the same loop.
__attribute__((always_inline)) inline void PeakRowBody(const std::uint8_t* above,
                                                       const std::uint8_t* centre,
                                                       const std::uint8_t* below, int cols,
                                                       std::uint8_t* out) {
  for (int x = 3; x < cols - 3; ++x) {
    std::uint8_t n = std::max(std::max(above[x - 1], above[x]), above[x + 1]);
    n = std::max(n, std::max(std::max(below[x - 1], below[x]), below[x + 1]));
    n = std::max(n, std::max(centre[x - 1], centre[x + 1]));
    out[x] = centre[x] > n ? centre[x] : std::uint8_t{0};
  }
}

void PeakRowPortable(const std::uint8_t* above, const std::uint8_t* centre,
                     const std::uint8_t* below, int cols, std::uint8_t* out) {
  PeakRowBody(above, centre, below, cols, out);
}

int ScanRowPortable(const std::uint8_t* row, int x0, int x1, int floor, int* xs) {
  int n = 0;
  for (int x = x0; x < x1; ++x) {
    if (row[x] > floor) xs[n++] = x;
  }
  return n;
}

#if VO_HAVE_AVX2_DISPATCH
// The strongest 9-arc of 16 difference vectors, lane by lane: the minimum of
// 9 contiguous values as min(min of 4, min of the next 4, the 9th), the
// minima of 2 and 4 shared between the 16 starting points.
__attribute__((always_inline, target("avx2"))) inline __m256i ArcStrength256(const __m256i* e) {
  __m256i m2[16], m4[16];
  for (int k = 0; k < 16; ++k) m2[k] = _mm256_min_epu8(e[k], e[(k + 1) & 15]);
  for (int k = 0; k < 16; ++k) m4[k] = _mm256_min_epu8(m2[k], m2[(k + 2) & 15]);
  __m256i best = _mm256_setzero_si256();
  for (int k = 0; k < 16; ++k) {
    const __m256i m9 = _mm256_min_epu8(_mm256_min_epu8(m4[k], m4[(k + 4) & 15]), e[(k + 8) & 15]);
    best = _mm256_max_epu8(best, m9);
  }
  return best;
}

__attribute__((target("avx2"))) void StrengthRowAvx2(const std::uint8_t* const* rows, int cols,
                                                     std::uint8_t* out) {
  const std::uint8_t* ring[16];
  for (int k = 0; k < 16; ++k) ring[k] = rows[3 + kDy[k]] + kDx[k];
  int x = 3;
  // Loads reach x + 31 + 3 < cols.
  for (; x + 32 + 3 <= cols; x += 32) {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rows[3] + x));
    __m256i brighter[16], darker[16];
    for (int k = 0; k < 16; ++k) {
      const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ring[k] + x));
      brighter[k] = _mm256_subs_epu8(c, v);
      darker[k] = _mm256_subs_epu8(v, c);
    }
    const __m256i m = _mm256_max_epu8(ArcStrength256(brighter), ArcStrength256(darker));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), m);
  }
  for (; x < cols - 3; ++x) out[x] = StrengthAt(rows, x);
}

__attribute__((target("avx2"))) void PeakRowAvx2(const std::uint8_t* above,
                                                 const std::uint8_t* centre,
                                                 const std::uint8_t* below, int cols,
                                                 std::uint8_t* out) {
  PeakRowBody(above, centre, below, cols, out);
}

__attribute__((target("avx2"))) int ScanRowAvx2(const std::uint8_t* row, int x0, int x1,
                                                int floor, int* xs) {
  const __m256i lo = _mm256_set1_epi8(static_cast<char>(floor + 1));
  int n = 0, x = x0;
  for (; x + 32 <= x1; x += 32) {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + x));
    // v >= floor + 1 exactly where max(v, floor + 1) == v.
    auto bits = static_cast<std::uint32_t>(
        _mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_max_epu8(v, lo), v)));
    while (bits != 0) {
      xs[n++] = x + __builtin_ctz(bits);
      bits &= bits - 1;
    }
  }
  return n + ScanRowPortable(row, x, x1, floor, xs + n);
}

// The AVX-512BW builds: 64 pixels per step, the row's last partial step by
// masked loads and stores (masked-off bytes are neither read nor written).
// GCC 12 warns inside its own AVX-512 intrinsics (their undefined
// pass-through operands: GCC PR105593); the code here initialises what it uses.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((always_inline, target("avx512f,avx512bw"))) inline __m512i ArcStrength512(
    const __m512i* e) {
  __m512i m2[16], m4[16];
  for (int k = 0; k < 16; ++k) m2[k] = _mm512_min_epu8(e[k], e[(k + 1) & 15]);
  for (int k = 0; k < 16; ++k) m4[k] = _mm512_min_epu8(m2[k], m2[(k + 2) & 15]);
  __m512i best = _mm512_setzero_si512();
  for (int k = 0; k < 16; ++k) {
    const __m512i m9 = _mm512_min_epu8(_mm512_min_epu8(m4[k], m4[(k + 4) & 15]), e[(k + 8) & 15]);
    best = _mm512_max_epu8(best, m9);
  }
  return best;
}

__attribute__((always_inline, target("avx512f,avx512bw"))) inline __mmask64 FirstLanes(int n) {
  return n >= 64 ? ~__mmask64{0} : ((__mmask64{1} << n) - 1);
}

__attribute__((target("avx512f,avx512bw"))) void StrengthRowAvx512(const std::uint8_t* const* rows,
                                                                   int cols, std::uint8_t* out) {
  const std::uint8_t* ring[16];
  for (int k = 0; k < 16; ++k) ring[k] = rows[3 + kDy[k]] + kDx[k];
  for (int x = 3; x < cols - 3; x += 64) {
    const __mmask64 lanes = FirstLanes(cols - 3 - x);
    const __m512i v = _mm512_maskz_loadu_epi8(lanes, rows[3] + x);
    __m512i brighter[16], darker[16];
    for (int k = 0; k < 16; ++k) {
      const __m512i c = _mm512_maskz_loadu_epi8(lanes, ring[k] + x);
      brighter[k] = _mm512_subs_epu8(c, v);
      darker[k] = _mm512_subs_epu8(v, c);
    }
    const __m512i m = _mm512_max_epu8(ArcStrength512(brighter), ArcStrength512(darker));
    _mm512_mask_storeu_epi8(out + x, lanes, m);
  }
}

__attribute__((target("avx512f,avx512bw"))) void PeakRowAvx512(const std::uint8_t* above,
                                                               const std::uint8_t* centre,
                                                               const std::uint8_t* below,
                                                               int cols, std::uint8_t* out) {
  PeakRowBody(above, centre, below, cols, out);
}

__attribute__((target("avx512f,avx512bw"))) int ScanRowAvx512(const std::uint8_t* row, int x0,
                                                              int x1, int floor, int* xs) {
  const __m512i lo = _mm512_set1_epi8(static_cast<char>(floor));
  int n = 0;
  for (int x = x0; x < x1; x += 64) {
    const __mmask64 lanes = FirstLanes(x1 - x);
    const __m512i v = _mm512_maskz_loadu_epi8(lanes, row + x);
    std::uint64_t bits = _mm512_mask_cmpgt_epu8_mask(lanes, v, lo);
    while (bits != 0) {
      xs[n++] = x + __builtin_ctzll(bits);
      bits &= bits - 1;
    }
  }
  return n;
}
#pragma GCC diagnostic pop
#endif

struct NamedBuilds {
  Builds builds;
  const char* name;
};

// The builds this CPU runs, the fastest first.
const std::vector<NamedBuilds>& AllBuilds() {
  static const std::vector<NamedBuilds> all = [] {
    std::vector<NamedBuilds> b;
#if VO_HAVE_AVX2_DISPATCH
    if (CpuHasAvx512bw()) b.push_back({{&StrengthRowAvx512, &PeakRowAvx512, &ScanRowAvx512}, "avx512bw"});
    if (CpuHasAvx2()) b.push_back({{&StrengthRowAvx2, &PeakRowAvx2, &ScanRowAvx2}, "avx2"});
#endif
    b.push_back({{&StrengthRowPortable, &PeakRowPortable, &ScanRowPortable}, "portable"});
    return b;
  }();
  return all;
}

const Builds* FindBuilds(const std::string& name) {
  const std::vector<NamedBuilds>& all = AllBuilds();
  if (name.empty()) return &all.front().builds;
  for (const NamedBuilds& b : all) {
    if (name == b.name) return &b.builds;
  }
  return nullptr;
}

void MakeStrength(const cv::Mat& image, const Builds& b, cv::Mat* m) {
  m->create(image.size(), CV_8UC1);
  m->setTo(0);
  if (image.rows < 7 || image.cols < 7) return;
  const std::uint8_t* rows[7];
  for (int y = 3; y < image.rows - 3; ++y) {
    for (int j = 0; j < 7; ++j) rows[j] = image.ptr<std::uint8_t>(y - 3 + j);
    b.strength(rows, image.cols, m->ptr<std::uint8_t>(y));
  }
}

void MakePeak(const cv::Mat& m, const Builds& b, cv::Mat* p) {
  p->create(m.size(), CV_8UC1);
  p->setTo(0);
  if (m.rows < 7 || m.cols < 7) return;
  for (int y = 3; y < m.rows - 3; ++y) {
    b.peak(m.ptr<std::uint8_t>(y - 1), m.ptr<std::uint8_t>(y), m.ptr<std::uint8_t>(y + 1), m.cols,
           p->ptr<std::uint8_t>(y));
  }
}

// The self-check: noise (dense corners and ties), smoothed noise (corners as
// in real images), flat blocks and steps (plateaus: equal neighbours), cells
// inside and at the image's edges, every threshold regime, with and without
// suppression.
bool ReproducesOpenCv() {
  cv::Mat image(97, 211, CV_8UC1);
  cv::RNG rng(20261224);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::Mat smooth;
  cv::GaussianBlur(image(cv::Rect(0, 0, 120, 97)), smooth, cv::Size(7, 7), 1.5);
  smooth.copyTo(image(cv::Rect(0, 0, 120, 97)));
  image(cv::Rect(130, 10, 30, 25)).setTo(200);
  image(cv::Rect(150, 40, 40, 30)).setTo(20);
  image(cv::Rect(140, 75, 8, 8)).setTo(255);
  Fast9 fast;
  if (!fast.Compute(image)) return false;
  const cv::Rect whole(0, 0, image.cols, image.rows);
  const cv::Rect cells[] = {cv::Rect(4, 4, 60, 40), cv::Rect(60, 30, 90, 50),
                            cv::Rect(0, 0, 50, 30), cv::Rect(150, 60, 61, 37), whole};
  for (const int t : {1, 3, 8, 20, 45, 90}) {
    for (const bool nonmax : {true, false}) {
      for (const cv::Rect& cell : cells) {
        const cv::Rect roi =
            cv::Rect(cell.x - 4, cell.y - 4, cell.width + 8, cell.height + 8) & whole;
        std::vector<cv::KeyPoint> kps;
        cv::FAST(image(roi), kps, t, nonmax, cv::FastFeatureDetector::TYPE_9_16);
        std::vector<Feature2D> want, got;
        for (const cv::KeyPoint& kp : kps) {
          const double u = kp.pt.x + roi.x, v = kp.pt.y + roi.y;
          if (!cell.contains(cv::Point(static_cast<int>(u), static_cast<int>(v)))) continue;
          Feature2D f;
          f.uv = Eigen::Vector2d(u, v);
          f.score = kp.response;
          want.push_back(f);
        }
        fast.Collect(cell, t, nonmax, &got);
        if (want.size() != got.size()) return false;
        for (std::size_t i = 0; i < want.size(); ++i) {
          if (want[i].uv != got[i].uv || want[i].score != got[i].score) return false;
        }
      }
    }
  }
  return true;
}

}  // namespace

bool Fast9::Available() {
  static const bool available = [] {
    try {
      return std::string(AllBuilds().front().name) != "portable" && ReproducesOpenCv();
    } catch (const cv::Exception&) {
      return false;
    }
  }();
  return available;
}

std::vector<std::string> Fast9::Kernels() {
  std::vector<std::string> names;
  for (const NamedBuilds& b : AllBuilds()) names.emplace_back(b.name);
  return names;
}

bool Fast9::Compute(const cv::Mat& image, const std::string& kernel) {
  const Builds* b = FindBuilds(kernel);
  if (b == nullptr || image.type() != CV_8UC1) return false;
  MakeStrength(image, *b, &strength_);
  MakePeak(strength_, *b, &peak_);
  return true;
}

void Fast9::Collect(const cv::Rect& cell_in, int threshold, bool nonmax,
                    std::vector<Feature2D>* out) const {
  if (out == nullptr || strength_.empty()) return;
  const cv::Rect cell = cell_in & cv::Rect(0, 0, strength_.cols, strength_.rows);
  if (cell.empty()) return;
  const int t = std::min(std::max(threshold, 0), 255);
  // A corner: M > t; kept by the suppression: P > max(t, 1) (header).
  const int floor = nonmax ? std::max(t, 1) : t;
  if (floor >= 255) return;
  const cv::Mat& map = nonmax ? peak_ : strength_;
  const ScanRowFn scan = AllBuilds().front().builds.scan;
  constexpr int kChunk = 256;
  int xs[kChunk];
  for (int y = cell.y; y < cell.y + cell.height; ++y) {
    const std::uint8_t* row = map.ptr<std::uint8_t>(y);
    for (int x0 = cell.x; x0 < cell.x + cell.width; x0 += kChunk) {
      const int x1 = std::min(x0 + kChunk, cell.x + cell.width);
      const int n = scan(row, x0, x1, floor, xs);
      for (int i = 0; i < n; ++i) {
        Feature2D f;
        f.uv = Eigen::Vector2d(xs[i], y);
        // cv::FAST's response: the score with suppression, 0 without (it
        // scores corners only to suppress them).
        f.score = nonmax ? row[xs[i]] - 1 : 0;
        out->push_back(f);
      }
    }
  }
}

}  // namespace internal
}  // namespace vo
