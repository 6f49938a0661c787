// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// A small deterministic RNG (splitmix64) so simulated data are identical
// across standard libraries (std::*_distribution is implementation-defined).
#pragma once

#include <cmath>
#include <cstdint>

namespace vo {
namespace sim {
namespace internal {

/// A seed hashed (the splitmix64 finaliser), for streams whose seeds are
/// consecutive integers: Rng(s + 1) yields Rng(s)'s stream shifted by one
/// draw, so e.g. per-frame noise seeded with frame numbers would repeat the
/// previous frame's noise a few pixels over (issue 12: exactly what it did).
inline std::uint64_t HashSeed(std::uint64_t s) {
  std::uint64_t z = s + 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ULL + 0x632BE59BD9B4E019ULL) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double a, double b) { return a + (b - a) * Uniform(); }
  /// Standard normal (Box-Muller, one value per call).
  double Gaussian() {
    double u1 = Uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  int UniformInt(int n) { return static_cast<int>(Uniform() * n); }

 private:
  std::uint64_t state_;
};

}  // namespace internal
}  // namespace sim
}  // namespace vo
