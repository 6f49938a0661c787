// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Rigidity test #1 (Doc 6.5 p.24; Matthies thesis 5.2.1 via VSrigidity_ai()).
#include "vo/outlier_rejector/rigidity.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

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
};

// a_ij of Doc 6.5 p.24: squared change in distance over its propagated
// variance (first-order projection of the 3x3 covariances on the pair
// directions).
double PairScore(const StereoFeature& pi, const StereoFeature& pj, const StereoFeature& qi,
                 const StereoFeature& qj) {
  const Eigen::Vector3d dp = pi.p_cam - pj.p_cam;
  const Eigen::Vector3d dq = qi.p_cam - qj.p_cam;
  const double lp = dp.norm(), lq = dq.norm();
  const double delta = lq - lp;
  double var = 0.0;
  if (lp > 0.0) {
    const Eigen::Vector3d u = dp / lp;
    var += u.dot((pi.covariance + pj.covariance) * u);
  } else {
    var += (pi.covariance + pj.covariance).trace() / 3.0;  // direction undefined
  }
  if (lq > 0.0) {
    const Eigen::Vector3d v = dq / lq;
    var += v.dot((qi.covariance + qj.covariance) * v);
  } else {
    var += (qi.covariance + qj.covariance).trace() / 3.0;
  }
  var = std::max(var, 1e-300);
  return delta * delta / var;
}

Status RigidityRejector::DoReject(const RejectionInput& input,
                                  std::vector<std::uint8_t>* inlier) {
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

  // Pair graph: all pairs, or max_partners random partners per feature.
  std::vector<std::vector<Edge>> adj(n);
  auto add = [&](int a, int b) {
    const double s = PairScore(prev[ids[a]], prev[ids[b]], curr[ids[a]], curr[ids[b]]);
    adj[a].push_back({b, s});
    adj[b].push_back({a, s});
  };
  if (options_.max_partners == 0 || options_.max_partners >= n - 1) {
    // Every feature ends with n - 1 edges (session 9 profile: growing them
    // one by one was 1.7 % of best's time).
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

  std::vector<char> alive(n, 1);
  std::vector<double> sum(n, 0.0);
  std::vector<int> count(n, 0);
  for (int a = 0; a < n; ++a) {
    for (const Edge& e : adj[a]) {
      sum[a] += e.a;
      ++count[a];
    }
  }
  const bool median = options_.score == "median";
  std::vector<double> buf;
  auto score = [&](int a) -> double {
    if (count[a] == 0) return 0.0;
    if (!median) return sum[a] / count[a];
    buf.clear();
    for (const Edge& e : adj[a])
      if (alive[e.other]) buf.push_back(e.a);
    std::nth_element(buf.begin(), buf.begin() + buf.size() / 2, buf.end());
    return buf[buf.size() / 2];
  };
  int remaining = n;
  while (remaining > options_.min_inliers) {
    int worst = -1;
    double worst_score = -1.0;
    for (int a = 0; a < n; ++a) {
      if (!alive[a]) continue;
      const double s = score(a);
      if (s > worst_score) {
        worst_score = s;
        worst = a;
      }
    }
    if (worst < 0 || !(worst_score > options_.threshold)) break;
    alive[worst] = 0;
    --remaining;
    (*inlier)[ids[worst]] = 0;
    for (const Edge& e : adj[worst]) {
      if (!alive[e.other]) continue;
      sum[e.other] -= e.a;
      --count[e.other];
    }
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
