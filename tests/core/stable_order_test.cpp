// vo-test-libs: vo_core
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "core/stable_order.h"

#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace vo {
namespace internal {
namespace {

std::vector<int> Reference(const std::vector<double>& key) {
  std::vector<int> order(key.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  return order;
}

// The kinds of keys the callers sort by, and the ones that must take the
// fallback: every order equal to std::stable_sort's.
TEST(StableOrder, GivesStableSortsOrderForEveryKindOfKey) {
  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int fallbacks_seen = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = trial % 7 == 0 ? static_cast<int>(unit(rng) * 3) : 1 + static_cast<int>(unit(rng) * 1500);
    std::vector<double> key(static_cast<std::size_t>(n));
    const int kind = trial % 8;
    for (double& k : key) {
      switch (kind) {
        case 0: k = std::floor(unit(rng) * 376); break;           // image rows of level 0
        case 1: k = -std::floor(unit(rng) * 256); break;          // negated FAST scores
        case 2: k = 2.0 * std::floor(unit(rng) * 188) + 0.5; break;  // level-1 rows
        case 3: k = unit(rng) * 376; break;                        // sub-pixel rows
        case 4: k = unit(rng) * 0.5; break;                        // one bucket, many keys
        case 5: k = unit(rng) < 0.5 ? 0.0 : -0.0; break;           // signed zeros tie
        case 6: k = unit(rng) * 1e12 - 5e11; break;                // wide: the fallback
        default: k = std::floor(unit(rng) * 3) - 1.0; break;        // heavy ties
      }
    }
    if (kind == 6) ++fallbacks_seen;
    std::vector<int> order;
    StableOrder(key, &order);
    ASSERT_EQ(order, Reference(key)) << "trial " << trial << " kind " << kind << " n " << n;
  }
  EXPECT_GT(fallbacks_seen, 0);
}

TEST(StableOrder, NonFiniteKeysTakeStdStableSort) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> key{3.0, inf, 1.0, -inf, 2.0, 1.0};
  std::vector<int> order;
  StableOrder(key, &order);
  EXPECT_EQ(order, Reference(key));
  EXPECT_EQ(order, (std::vector<int>{3, 2, 5, 4, 0, 1}));
}

TEST(StableOrder, EmptyAndSingle) {
  std::vector<int> order{7, 8};
  StableOrder({}, &order);
  EXPECT_TRUE(order.empty());
  StableOrder({42.0}, &order);
  EXPECT_EQ(order, std::vector<int>{0});
}

TEST(StableSortIndicesByKey, ShortAndLongRunsAreStable) {
  std::mt19937 rng(7);
  for (int n : {0, 1, 2, 31, 32, 33, 200}) {
    std::vector<double> key(static_cast<std::size_t>(n));
    for (double& k : key) k = static_cast<double>(rng() % 5);
    std::vector<int> idx(static_cast<std::size_t>(n));
    std::iota(idx.begin(), idx.end(), 0);
    StableSortIndicesByKey(key.data(), idx.data(), idx.data() + n);
    EXPECT_EQ(idx, Reference(key)) << n;
  }
}

}  // namespace
}  // namespace internal
}  // namespace vo
