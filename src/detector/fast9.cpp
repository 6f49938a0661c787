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

// rows[0..6] are the image rows y - 3 .. y + 3; out[x] = M at (x, y) where
// it exceeds floor[x], else 0, for x in [3, cols - 3) (the caller zeroes the
// rest).
using StrengthRowFn = void (*)(const std::uint8_t* const* rows, int cols,
                               const std::uint8_t* floor, std::uint8_t* out);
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

std::uint8_t Above(std::uint8_t m, int floor) { return m > floor ? m : std::uint8_t{0}; }

void StrengthRowPortable(const std::uint8_t* const* rows, int cols, const std::uint8_t* floor,
                         std::uint8_t* out) {
  for (int x = 3; x < cols - 3; ++x) out[x] = Above(StrengthAt(rows, x), floor[x]);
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

// Nonzero in the lanes where two circle-adjacent compass points (circle
// positions 0, 4, 8, 12) both exceed the floor: every 9-arc holds two of
// them, so elsewhere M <= floor. q[i] = the difference at position 4 i minus
// the floor, saturated.
__attribute__((always_inline, target("avx2"))) inline __m256i CompassPairs256(const __m256i* q) {
  const __m256i a = _mm256_max_epu8(_mm256_min_epu8(q[0], q[1]), _mm256_min_epu8(q[1], q[2]));
  const __m256i b = _mm256_max_epu8(_mm256_min_epu8(q[2], q[3]), _mm256_min_epu8(q[3], q[0]));
  return _mm256_max_epu8(a, b);
}

__attribute__((target("avx2"))) void StrengthRowAvx2(const std::uint8_t* const* rows, int cols,
                                                     const std::uint8_t* floor,
                                                     std::uint8_t* out) {
  const std::uint8_t* ring[16];
  for (int k = 0; k < 16; ++k) ring[k] = rows[3 + kDy[k]] + kDx[k];
  const __m256i zero = _mm256_setzero_si256();
  int x = 3;
  // Loads reach x + 31 + 3 < cols.
  for (; x + 32 + 3 <= cols; x += 32) {
    const __m256i f = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(floor + x));
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rows[3] + x));
    __m256i brighter[16], darker[16];
    for (int k = 0; k < 16; ++k) {
      const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ring[k] + x));
      brighter[k] = _mm256_subs_epu8(c, v);
      darker[k] = _mm256_subs_epu8(v, c);
    }
    __m256i qb[4], qd[4];
    for (int i = 0; i < 4; ++i) {
      qb[i] = _mm256_subs_epu8(brighter[4 * i], f);
      qd[i] = _mm256_subs_epu8(darker[4 * i], f);
    }
    const __m256i maybe = _mm256_max_epu8(CompassPairs256(qb), CompassPairs256(qd));
    if (_mm256_testz_si256(maybe, maybe)) {  // no corner above the floor here
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), zero);
      continue;
    }
    const __m256i m = _mm256_max_epu8(ArcStrength256(brighter), ArcStrength256(darker));
    const __m256i low = _mm256_cmpeq_epi8(_mm256_subs_epu8(m, f), zero);  // m <= floor
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), _mm256_andnot_si256(low, m));
  }
  for (; x < cols - 3; ++x) out[x] = Above(StrengthAt(rows, x), floor[x]);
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
  // Cleared upper state before the scalar tail (GCC 12 makes it a tail jump
  // without vzeroupper; legacy-SSE code after dirty AVX state runs slowly).
  _mm256_zeroupper();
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

// CompassPairs256's test as a lane mask: d[k] > floor for two circle-adjacent
// compass points.
__attribute__((always_inline, target("avx512f,avx512bw"))) inline __mmask64 CompassPairs512(
    const __m512i* d, __m512i f) {
  const __mmask64 n = _mm512_cmpgt_epu8_mask(d[0], f), e = _mm512_cmpgt_epu8_mask(d[4], f);
  const __mmask64 s = _mm512_cmpgt_epu8_mask(d[8], f), w = _mm512_cmpgt_epu8_mask(d[12], f);
  return (n & e) | (e & s) | (s & w) | (w & n);
}

__attribute__((target("avx512f,avx512bw"))) void StrengthRowAvx512(const std::uint8_t* const* rows,
                                                                   int cols,
                                                                   const std::uint8_t* floor,
                                                                   std::uint8_t* out) {
  const std::uint8_t* ring[16];
  for (int k = 0; k < 16; ++k) ring[k] = rows[3 + kDy[k]] + kDx[k];
  const __m512i none = _mm512_set1_epi8(static_cast<char>(255));
  for (int x = 3; x < cols - 3; x += 64) {
    const __mmask64 lanes = FirstLanes(cols - 3 - x);
    const __m512i f = _mm512_maskz_loadu_epi8(lanes, floor + x);
    if (_mm512_mask_cmpneq_epu8_mask(lanes, f, none) == 0) {  // outside every cell
      _mm512_mask_storeu_epi8(out + x, lanes, _mm512_setzero_si512());
      continue;
    }
    const __m512i v = _mm512_maskz_loadu_epi8(lanes, rows[3] + x);
    __m512i brighter[16], darker[16];
    for (int k = 0; k < 16; ++k) {
      const __m512i c = _mm512_maskz_loadu_epi8(lanes, ring[k] + x);
      brighter[k] = _mm512_subs_epu8(c, v);
      darker[k] = _mm512_subs_epu8(v, c);
    }
    // No corner above the floor in these lanes: zeros (the test of
    // CompassPairs256).
    if ((CompassPairs512(brighter, f) | CompassPairs512(darker, f)) == 0) {
      _mm512_mask_storeu_epi8(out + x, lanes, _mm512_setzero_si512());
      continue;
    }
    const __m512i m = _mm512_max_epu8(ArcStrength512(brighter), ArcStrength512(darker));
    _mm512_mask_storeu_epi8(out + x, lanes,
                            _mm512_maskz_mov_epi8(_mm512_cmpgt_epu8_mask(m, f), m));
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
    if (CpuHasAvx512bw()) {
      b.push_back({{&StrengthRowAvx512, &PeakRowAvx512, &ScanRowAvx512}, "avx512bw"});
    }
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

// A map of `size` whose 3-px frame is 0 (the rows kernels write the inside);
// all 0 when there is no inside.
void MakeFramedMap(const cv::Size& size, cv::Mat* map) {
  map->create(size, CV_8UC1);
  if (size.height < 7 || size.width < 7) {
    map->setTo(0);
    return;
  }
  map->rowRange(0, 3).setTo(0);
  map->rowRange(size.height - 3, size.height).setTo(0);
  map->colRange(0, 3).setTo(0);
  map->colRange(size.width - 3, size.width).setTo(0);
}

// floors[x] for row y: the lowest floor of the cells whose rectangle, grown
// by 1 px (the suppression's reach), holds (x, y); 255 where none does.
// Returns false when no cell reaches row y.
bool FloorRow(const std::vector<Fast9Cell>& cells, int y, int cols, std::vector<int>* cover,
              std::vector<std::uint8_t>* floors) {
  auto reaches = [y](const Fast9Cell& c) {
    return c.rect.width > 0 && y >= c.rect.y - 1 && y < c.rect.y + c.rect.height + 1;
  };
  // The same cells as the previous row's: its floors.
  std::size_t n = 0;
  bool same = !floors->empty();
  for (std::size_t i = 0; i < cells.size() && same; ++i) {
    if (!reaches(cells[i])) continue;
    same = n < cover->size() && (*cover)[n] == static_cast<int>(i);
    ++n;
  }
  if (same && n == cover->size()) return n > 0;
  cover->clear();
  floors->assign(static_cast<std::size_t>(cols), 255);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Fast9Cell& c = cells[i];
    if (!reaches(c)) continue;
    cover->push_back(static_cast<int>(i));
    const auto f = static_cast<std::uint8_t>(std::min(std::max(c.floor, 0), 255));
    const int x0 = std::max(c.rect.x - 1, 0), x1 = std::min(c.rect.x + c.rect.width + 1, cols);
    for (int x = x0; x < x1; ++x) {
      std::uint8_t& g = (*floors)[static_cast<std::size_t>(x)];
      g = std::min(g, f);
    }
  }
  return !cover->empty();
}

// `cover` and `floors` are scratch (their buffers kept between calls); they
// start empty here, so the first row computes its floors.
void MakeStrength(const cv::Mat& image, const std::vector<Fast9Cell>& cells, const Builds& b,
                  std::vector<int>* cover_scratch, std::vector<std::uint8_t>* floor_scratch,
                  cv::Mat* m) {
  MakeFramedMap(image.size(), m);
  if (image.rows < 7 || image.cols < 7) return;
  const std::uint8_t* rows[7];
  std::vector<int>& cover = *cover_scratch;
  std::vector<std::uint8_t>& floors = *floor_scratch;
  cover.clear();
  floors.clear();
  for (int y = 3; y < image.rows - 3; ++y) {
    std::uint8_t* out = m->ptr<std::uint8_t>(y);
    if (!FloorRow(cells, y, image.cols, &cover, &floors)) {
      std::fill(out + 3, out + image.cols - 3, std::uint8_t{0});
      continue;
    }
    for (int j = 0; j < 7; ++j) rows[j] = image.ptr<std::uint8_t>(y - 3 + j);
    b.strength(rows, image.cols, floors.data(), out);
  }
}

void MakePeak(const cv::Mat& m, const Builds& b, cv::Mat* p) {
  MakeFramedMap(m.size(), p);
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
  Fast9 fast, floored;
  if (!fast.Compute(image) || !floored.Compute(image, 8)) return false;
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
        (t >= 8 ? floored : fast).Collect(cell, t, nonmax, &got);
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

bool Fast9::Compute(const cv::Mat& image, int floor, const std::string& kernel) {
  return Compute(image, {Fast9Cell{cv::Rect(0, 0, image.cols, image.rows), floor}}, kernel);
}

bool Fast9::Compute(const cv::Mat& image, const std::vector<Fast9Cell>& cells,
                    const std::string& kernel) {
  const Builds* b = FindBuilds(kernel);
  if (b == nullptr || image.type() != CV_8UC1) return false;
  MakeStrength(image, cells, *b, &cover_, &floors_, &strength_);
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
