// vo-test-libs: vo_core vo_stereo_matcher_box_candidates
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "stereo_matcher/box_candidates.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace vo {
namespace internal {
namespace {

// Features in 4-px bands of rows, each band sorted by column (brief_stereo's
// RowIndex), with one descriptor row pointer each.
struct Bands {
  std::vector<double> u, v;
  std::vector<std::uint8_t> bytes;
  std::vector<const std::uint8_t*> rows;
  std::vector<int> start;
  BandedFeatures View(bool finite) const {
    return {u.data(), v.data(), rows.data(), start.data(), finite};
  }
};

Bands MakeBands(std::mt19937* rng, int n, double width, double height) {
  std::uniform_real_distribution<double> ux(0.0, width), vy(0.0, height);
  std::vector<std::pair<double, double>> p(static_cast<std::size_t>(n));
  for (auto& q : p) {
    // Half on the pixel grid (level-0 FAST corners), half sub-pixel.
    q = {ux(*rng), vy(*rng)};
    if ((*rng)() % 2 == 0) q = {std::floor(q.first), std::floor(q.second)};
  }
  const int nb = static_cast<int>(height / 4.0) + 1;
  std::stable_sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    const int ba = static_cast<int>(a.second / 4.0), bb = static_cast<int>(b.second / 4.0);
    return ba != bb ? ba < bb : a.first < b.first;
  });
  Bands b;
  b.start.assign(static_cast<std::size_t>(nb) + 1, 0);
  b.bytes.resize(static_cast<std::size_t>(n) * 32);
  for (int k = 0; k < n; ++k) {
    b.u.push_back(p[static_cast<std::size_t>(k)].first);
    b.v.push_back(p[static_cast<std::size_t>(k)].second);
    b.rows.push_back(b.bytes.data() + 32 * k);
    ++b.start[static_cast<std::size_t>(p[static_cast<std::size_t>(k)].second / 4.0) + 1];
  }
  for (int i = 0; i < nb; ++i) b.start[i + 1] += b.start[i];
  return b;
}

BoxQuery MakeQuery(std::mt19937* rng, double width, double height, int nb) {
  std::uniform_real_distribution<double> ux(-20.0, width + 20.0), vy(-20.0, height + 20.0);
  BoxQuery q;
  q.x = ux(*rng);
  q.y = vy(*rng);
  if ((*rng)() % 3 == 0) q.x = std::floor(q.x);  // on the grid: ties with the limits
  q.left_side = (*rng)() % 2 == 0;
  q.d_min = 3.8;
  q.d_max = (*rng)() % 4 == 0 ? 388.0 : 60.0;
  q.max_dy = 15.0;
  q.b0 = std::max(0, static_cast<int>(std::floor((q.y - q.max_dy) / 4.0)));
  q.b1 = std::min(nb - 1, static_cast<int>(std::floor((q.y + q.max_dy) / 4.0)));
  return q;
}

// Every build against the portable one: the same positions, rows and count
// for 4000 queries over bands of every fill (empty, short, longer than 8).
TEST(BoxCandidates, EveryBuildFindsThePortableList) {
  const std::vector<std::string> kernels = BoxCandidateKernels();
  ASSERT_FALSE(kernels.empty());
  EXPECT_EQ(kernels.back(), "portable");
  std::mt19937 rng(20261224);
  int nonempty = 0;
  for (const int n : {0, 5, 300, 1300, 4000}) {
    const Bands b = MakeBands(&rng, n, 1241.0, 376.0);
    const int nb = static_cast<int>(b.start.size()) - 1;
    for (int t = 0; t < 800; ++t) {
      const BoxQuery q = MakeQuery(&rng, 1241.0, 376.0, nb);
      std::vector<int> want_pos(static_cast<std::size_t>(n) + 1), pos(want_pos.size());
      std::vector<const std::uint8_t*> want_cand(want_pos.size()), cand(want_pos.size());
      const int want = CollectBoxCandidatesWithKernel("portable", b.View(true), q,
                                                      want_pos.data(), want_cand.data());
      ASSERT_GE(want, 0);
      nonempty += want > 0 ? 1 : 0;
      // The box test itself, feature by feature, in band order.
      int direct = 0;
      for (int k = b.start[q.b0 <= q.b1 ? q.b0 : 0]; q.b0 <= q.b1 && k < b.start[q.b1 + 1]; ++k) {
        const double d = q.left_side ? q.x - b.u[k] : b.u[k] - q.x;
        if (d >= q.d_min && d <= q.d_max && std::abs(q.y - b.v[k]) <= q.max_dy) {
          ASSERT_LT(direct, want);
          EXPECT_EQ(want_pos[static_cast<std::size_t>(direct)], k);
          ++direct;
        }
      }
      EXPECT_EQ(direct, want);
      for (const std::string& k : kernels) {
        const int got = CollectBoxCandidatesWithKernel(k, b.View(true), q, pos.data(), cand.data());
        ASSERT_EQ(got, want) << k << " n " << n << " query " << t;
        for (int i = 0; i < want; ++i) {
          EXPECT_EQ(pos[static_cast<std::size_t>(i)], want_pos[static_cast<std::size_t>(i)]) << k;
          EXPECT_EQ(cand[static_cast<std::size_t>(i)], want_cand[static_cast<std::size_t>(i)]) << k;
        }
      }
    }
  }
  EXPECT_GT(nonempty, 1000);
}

TEST(BoxCandidates, UnknownBuildAndNonFiniteFeatures) {
  std::mt19937 rng(5);
  Bands b = MakeBands(&rng, 50, 200.0, 40.0);
  const int nb = static_cast<int>(b.start.size()) - 1;
  BoxQuery q = MakeQuery(&rng, 200.0, 40.0, nb);
  std::vector<int> pos(51);
  std::vector<const std::uint8_t*> cand(51);
  EXPECT_EQ(CollectBoxCandidatesWithKernel("sse9", b.View(true), q, pos.data(), cand.data()), -1);
  // A NaN column: every build takes the portable walk (not all finite).
  b.u[3] = std::numeric_limits<double>::quiet_NaN();
  const int want = CollectBoxCandidatesWithKernel("portable", b.View(false), q, pos.data(), cand.data());
  for (const std::string& k : BoxCandidateKernels()) {
    EXPECT_EQ(CollectBoxCandidatesWithKernel(k, b.View(false), q, pos.data(), cand.data()), want);
  }
  // A NaN query finds nothing.
  q.x = std::numeric_limits<double>::quiet_NaN();
  for (const std::string& k : BoxCandidateKernels()) {
    EXPECT_EQ(CollectBoxCandidatesWithKernel(k, b.View(true), q, pos.data(), cand.data()), 0) << k;
  }
}

}  // namespace
}  // namespace internal
}  // namespace vo
