// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Rigidity test #1 (Doc 6.5 p.24; Matthies thesis 5.2.1 via VSrigidity_ai()).
#include "vo/outlier_rejector/rigidity.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "outlier_rejector/pair_scores.h"

namespace vo {
namespace internal {
namespace {

struct Edge {
  int other;
  double a;
};

class RigidityRejector final : public OutlierRejector {
 public:
  explicit RigidityRejector(const RigidityOptions& options) : options_(options) {}
  std::string name() const override { return "rigidity"; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }
  RejectorPhase phase() const override { return RejectorPhase::kBeforeFit; }

 private:
  Status DoReject(const RejectionInput& input, std::vector<std::uint8_t>* inlier) override;
  RigidityOptions options_;
  std::vector<double> pair_scores_;  // all-pairs mean: the upper triangle, kept between frames
};

Status RigidityRejector::DoReject(const RejectionInput& input, std::vector<std::uint8_t>* inlier) {
  const auto& prev = *input.prev;
  const auto& curr = *input.curr;
  std::vector<int> ids;
  for (std::size_t i = 0; i < prev.size(); ++i) {
    if (!(*inlier)[i]) continue;
    const bool finite = prev[i].p_cam.allFinite() && curr[i].p_cam.allFinite() &&
                        prev[i].covariance.allFinite() && curr[i].covariance.allFinite();
    if (!finite) {
      (*inlier)[i] = 0;  // unusable: cannot take part in any pair
      continue;
    }
    ids.push_back(static_cast<int>(i));
  }
  const int n = static_cast<int>(ids.size());
  if (n <= options_.min_inliers) return OkStatus();
  std::vector<PointCov> P(static_cast<std::size_t>(n)), Q(static_cast<std::size_t>(n));
  for (int a = 0; a < n; ++a) {
    P[a] = Pack(prev[ids[a]]);
    Q[a] = Pack(curr[ids[a]]);
  }

  std::vector<char> alive(n, 1);
  std::vector<double> sum(n, 0.0);
  std::vector<int> count(n, 0);
  auto eliminate = [&](auto&& score, auto&& for_each_edge) {
    int remaining = n;
    while (remaining > options_.min_inliers) {
      int worst = -1;
      double worst_score = -1.0;
      for (int a = 0; a < n; ++a) {
        if (!alive[a]) continue;
        const double sa = score(a);
        if (sa > worst_score) {
          worst_score = sa;
          worst = a;
        }
      }
      if (worst < 0 || !(worst_score > options_.threshold)) break;
      alive[worst] = 0;
      --remaining;
      (*inlier)[ids[worst]] = 0;
      for_each_edge(worst, [&](int other, double e) {
        if (!alive[other]) return;
        sum[other] -= e;
        --count[other];
      });
    }
  };
  auto mean = [&](int a) -> double { return count[a] == 0 ? 0.0 : sum[a] / count[a]; };

  const bool all_pairs = options_.max_partners == 0 || options_.max_partners >= n - 1;
  if (all_pairs && options_.score != "median") {
    // Every pair, mean score: no graph is stored (session 12: building the
    // n x (n - 1) edge lists was 6 % of best's frame). The upper triangle of
    // pair scores is computed in row chunks on the runner (a score depends on
    // its pair alone), then each feature's sum gets its scores in partner
    // order, as one serial pass adds them, whatever the thread count.
    const auto row = [n](int a) {
      return static_cast<std::size_t>(a) * static_cast<std::size_t>(2 * n - a - 1) / 2;
    };
    pair_scores_.resize(row(n));
    double* E = pair_scores_.data();
    const PointColumns Pc(P), Qc(Q);
    const int chunks = TaskChunks(task_runner(), n, 16);
    RunChunks(task_runner(), n, chunks, [&](int, int begin, int end) {
      // Ea[b - a - 1]: pair (a, b), b > a
      for (int a = begin; a < end; ++a) PairScoreRow(Pc, Qc, a, n, E + row(a));
    });
    auto score_of = [&](int a, int b) {  // a != b
      const int lo = std::min(a, b), hi = std::max(a, b);
      return E[row(lo) + static_cast<std::size_t>(hi - lo - 1)];
    };
    for (int a = 0; a < n; ++a) {
      count[a] = n - 1;
      for (int b = a + 1; b < n; ++b) {
        const double e = score_of(a, b);
        sum[a] += e;
        sum[b] += e;
      }
    }
    eliminate(mean, [&](int w, auto&& visit) {
      for (int o = 0; o < n; ++o) {
        if (o != w) visit(o, score_of(w, o));
      }
    });
    return OkStatus();
  }

  // Pair graph: all pairs, or max_partners random partners per feature.
  std::vector<std::vector<Edge>> adj(n);
  auto add = [&](int a, int b) {
    const double e = PairScore(P[a], P[b], Q[a], Q[b]);
    adj[a].push_back({b, e});
    adj[b].push_back({a, e});
  };
  if (all_pairs) {
    for (std::vector<Edge>& edges : adj) edges.reserve(static_cast<std::size_t>(n - 1));
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) add(a, b);
  } else {
    std::mt19937 rng(static_cast<std::uint32_t>(options_.seed));
    std::vector<std::vector<int>> chosen(n);
    // Each feature draws ceil(max_partners/2) partners; edges are symmetric,
    // so every feature ends with about max_partners.
    const int draws = (options_.max_partners + 1) / 2;
    std::uniform_int_distribution<int> pick(0, n - 2);
    for (int a = 0; a < n; ++a) {
      for (int k = 0; k < draws; ++k) {
        int b = pick(rng);
        if (b >= a) ++b;
        const int lo = std::min(a, b), hi = std::max(a, b);
        if (std::find(chosen[lo].begin(), chosen[lo].end(), hi) != chosen[lo].end()) continue;
        chosen[lo].push_back(hi);
        add(lo, hi);
      }
    }
  }
  for (int a = 0; a < n; ++a) {
    for (const Edge& e : adj[a]) {
      sum[a] += e.a;
      ++count[a];
    }
  }
  std::vector<double> buf;
  auto median = [&](int a) -> double {
    if (count[a] == 0) return 0.0;
    buf.clear();
    for (const Edge& e : adj[a])
      if (alive[e.other]) buf.push_back(e.a);
    std::nth_element(buf.begin(), buf.begin() + buf.size() / 2, buf.end());
    return buf[buf.size() / 2];
  };
  auto graph_edges = [&](int w, auto&& visit) {
    for (const Edge& e : adj[w]) visit(e.other, e.a);
  };
  if (options_.score == "median") {
    eliminate(median, graph_edges);
  } else {
    eliminate(mean, graph_edges);
  }
  return OkStatus();
}

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<OutlierRejector>> MakeRigidityRejector(const RigidityOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<OutlierRejector>(new internal::RigidityRejector(options));
}

}  // namespace vo
