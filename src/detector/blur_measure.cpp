// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "detector/blur_measure.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace vo {
namespace internal {

double EstimateNoiseSigma(const cv::Mat& gray8) {
  if (gray8.empty() || gray8.type() != CV_8UC1 || gray8.rows < 3 || gray8.cols < 3) return 0.0;
  // Integer sums (the same value as a double sum of these integers, exact
  // below 2^53; a vectorisable loop, session 12).
  std::int64_t sum = 0;
  long n = 0;
  for (int y = 1; y + 1 < gray8.rows; y += 4) {
    const std::uint8_t* a = gray8.ptr<std::uint8_t>(y - 1);
    const std::uint8_t* b = gray8.ptr<std::uint8_t>(y);
    const std::uint8_t* c = gray8.ptr<std::uint8_t>(y + 1);
    std::int64_t row = 0;
    for (int x = 1; x + 1 < gray8.cols; ++x) {
      const int r = (a[x - 1] + a[x + 1] + c[x - 1] + c[x + 1]) -
                    2 * (a[x] + c[x] + b[x - 1] + b[x + 1]) + 4 * b[x];
      row += std::abs(r);
    }
    sum += row;
    n += gray8.cols - 2;
  }
  if (n == 0) return 0.0;
  constexpr double kPi = 3.14159265358979323846;
  return std::sqrt(kPi / 2.0) * (static_cast<double>(sum) / static_cast<double>(n)) / 6.0;
}

namespace {

// Integer sums over every 4th row pair (y, y + 1), x in [0, cols - 1): the
// squared first differences along x and along y, and with kGrey the grey
// levels and their squares of row y (exact below 2^53, as in
// EstimateNoiseSigma; a vectorisable loop).
struct DifferenceSums {
  std::int64_t dx2 = 0, dy2 = 0, grey = 0, grey2 = 0;
  long n = 0;  ///< pixels summed
};

template <bool kGrey>
DifferenceSums SumDifferences(const cv::Mat& gray8) {
  DifferenceSums s;
  for (int y = 0; y + 1 < gray8.rows; y += 4) {
    const std::uint8_t* r0 = gray8.ptr<std::uint8_t>(y);
    const std::uint8_t* r1 = gray8.ptr<std::uint8_t>(y + 1);
    std::int64_t rx = 0, ry = 0, rs = 0, rs2 = 0;
    for (int x = 0; x + 1 < gray8.cols; ++x) {
      const int dx = r0[x + 1] - r0[x], dy = r1[x] - r0[x];
      rx += dx * dx;
      ry += dy * dy;
      if (kGrey) {
        rs += r0[x];
        rs2 += r0[x] * r0[x];
      }
    }
    s.dx2 += rx;
    s.dy2 += ry;
    s.grey += rs;
    s.grey2 += rs2;
    s.n += gray8.cols - 1;
  }
  return s;
}

}  // namespace

double MeanSquaredDifference(const cv::Mat& gray8) {
  if (gray8.empty() || gray8.type() != CV_8UC1) return 0.0;
  const DifferenceSums s = SumDifferences<false>(gray8);
  return s.n > 0 ? static_cast<double>(s.dx2 + s.dy2) / static_cast<double>(2 * s.n) : 0.0;
}

double NoiseDifferenceGain(int level) {
  if (level <= 0) return 2.0;
  // The level-0 kernel that produces one level-L pixel: h * up2(h) * ... ,
  // h = [1 4 6 4 1] / 16 with its taps 2^l apart at step l.
  std::vector<double> k{1.0};
  for (int l = 0; l < level; ++l) {
    const int step = 1 << l;
    static const double h[5] = {1 / 16.0, 4 / 16.0, 6 / 16.0, 4 / 16.0, 1 / 16.0};
    std::vector<double> out(k.size() + 4 * step, 0.0);
    for (std::size_t i = 0; i < k.size(); ++i) {
      for (int t = 0; t < 5; ++t) out[i + static_cast<std::size_t>(t * step)] += k[i] * h[t];
    }
    k.swap(out);
  }
  // A first difference at level L: the kernel minus itself 2^L pixels on, in
  // one direction; the separable kernel k in the other.
  const std::size_t s = static_cast<std::size_t>(1) << level;
  std::vector<double> d(k.size() + s, 0.0);
  for (std::size_t i = 0; i < k.size(); ++i) {
    d[i + s] += k[i];
    d[i] -= k[i];
  }
  double dd = 0.0, kk = 0.0;
  for (double v : d) dd += v * v;
  for (double v : k) kk += v * v;
  return dd * kk;
}

std::vector<double> SignalGradientEnergy(const std::vector<cv::Mat>& pyramid) {
  std::vector<double> s(pyramid.size(), 0.0);
  if (pyramid.empty()) return s;
  const double sigma0 = EstimateNoiseSigma(pyramid[0]);
  for (std::size_t l = 0; l < pyramid.size(); ++l) {
    const int level = static_cast<int>(l);
    double noise = NoiseDifferenceGain(level) * sigma0 * sigma0;
    if (level > 0) noise += 2.0 / 12.0;  // this level's own rounding to uint8
    s[l] = std::max(0.0, MeanSquaredDifference(pyramid[l]) - noise);
  }
  return s;
}

std::vector<double> BlurRatios(const std::vector<cv::Mat>& pyramid) {
  const std::vector<double> s = SignalGradientEnergy(pyramid);
  std::vector<double> q;
  for (std::size_t l = 0; l + 1 < s.size(); ++l) {
    q.push_back(s[l] > 0.0 ? std::sqrt(s[l + 1] / s[l]) : 2.0);
  }
  return q;
}

AxisSharpness MeasureAxisSharpness(const cv::Mat& gray8) {
  AxisSharpness out;
  if (gray8.empty() || gray8.type() != CV_8UC1 || gray8.rows < 3 || gray8.cols < 3) return out;
  const DifferenceSums s = SumDifferences<true>(gray8);
  if (s.n == 0) return out;
  const double sigma = EstimateNoiseSigma(gray8);
  const double noise = sigma * sigma;
  const double dn = static_cast<double>(s.n);
  const double mean = static_cast<double>(s.grey) / dn;
  const double var = static_cast<double>(s.grey2) / dn - mean * mean - noise;
  if (!(var > 0.0)) return out;
  out.x = std::max(0.0, static_cast<double>(s.dx2) / dn - 2.0 * noise) / var;
  out.y = std::max(0.0, static_cast<double>(s.dy2) / dn - 2.0 * noise) / var;
  return out;
}

}  // namespace internal
}  // namespace vo
