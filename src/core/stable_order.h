// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The order that std::stable_sort of the indices 0..n-1 by `key[i] < key[j]`
// gives, found faster for the keys the front ends sort by (image rows, FAST
// scores: a few hundred distinct integers or near-integers): one counting pass
// over unit-wide buckets of the key, then an insertion sort inside each bucket.
// For finite keys the sorted order with ties in index order is unique, so both
// give the same permutation; keys that are not all finite, or that spread over
// many more buckets than there are keys, take std::stable_sort itself (issue
// 17, session 21: the merge sorts of brief_stereo's row index, brief_temporal's
// current rows and fast_grid's score order were ~6 % of johansson's frame).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <vector>

namespace vo {
namespace internal {

/// Stable insertion sort of the indices [first, last) by key (a short run;
/// a long one takes std::stable_sort). Keys compared with <, as the callers'.
inline void StableSortIndicesByKey(const double* key, int* first, int* last) {
  constexpr std::ptrdiff_t kInsertionMax = 32;
  if (last - first > kInsertionMax) {
    std::stable_sort(first, last, [key](int a, int b) { return key[a] < key[b]; });
    return;
  }
  for (int* j = first + 1; j < last; ++j) {
    const int x = *j;
    int* i = j;
    while (i > first && key[x] < key[*(i - 1)]) {
      *i = *(i - 1);
      --i;
    }
    *i = x;
  }
}

/// *order = the indices 0..key.size()-1 sorted by key ascending, ties in
/// index order (std::stable_sort's result).
inline void StableOrder(const std::vector<double>& key, std::vector<int>* order) {
  const int n = static_cast<int>(key.size());
  order->resize(key.size());
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  bool finite = true;
  for (const double k : key) {
    finite = finite && std::isfinite(k);
    lo = std::min(lo, k);
    hi = std::max(hi, k);
  }
  const double base = std::floor(lo);
  const double span = std::floor(hi) - base;  // exact: both are integers
  if (n < 2 || !finite || !(span <= 4.0 * n + 64.0)) {
    std::iota(order->begin(), order->end(), 0);
    std::stable_sort(order->begin(), order->end(),
                     [&key](int a, int b) { return key[a] < key[b]; });
    return;
  }
  const int buckets = static_cast<int>(span) + 1;
  std::vector<int> bucket(key.size());
  std::vector<int> start(static_cast<std::size_t>(buckets) + 1, 0);
  for (int i = 0; i < n; ++i) {
    bucket[i] = static_cast<int>(std::floor(key[i]) - base);
    ++start[static_cast<std::size_t>(bucket[i]) + 1];
  }
  for (int b = 0; b < buckets; ++b) start[b + 1] += start[b];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int i = 0; i < n; ++i) (*order)[fill[bucket[i]]++] = i;  // index order kept
  for (int b = 0; b < buckets; ++b) {
    StableSortIndicesByKey(key.data(), order->data() + start[b], order->data() + start[b + 1]);
  }
}

}  // namespace internal
}  // namespace vo
