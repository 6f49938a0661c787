// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// ransac_f: Johansson 3.7.2, "F estimated with RANSAC" over all four image
// combinations, inliers within 2 px of the epipolar line.
#include "vo/outlier_rejector/ransac_f.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "outlier_rejector/epipolar_inliers.h"

namespace vo {
namespace {

// Uniform integer in [0, n) from mt19937 by rejection sampling (portable,
// unlike std::uniform_int_distribution).
std::uint32_t UniformIndex(std::mt19937* rng, std::uint32_t n) {
  const std::uint64_t range = 1ULL << 32;
  const std::uint64_t limit = range - range % n;
  for (;;) {
    const std::uint64_t r = (*rng)();
    if (r < limit) return static_cast<std::uint32_t>(r % n);
  }
}

// Similarity moving the centroid to 0 and the mean distance to sqrt(2).
bool Normalizer(const std::vector<Eigen::Vector2d>& x, const std::vector<int>& idx,
                Eigen::Matrix3d* T) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i : idx) c += x[i];
  c /= static_cast<double>(idx.size());
  double mean = 0.0;
  for (int i : idx) mean += (x[i] - c).norm();
  mean /= static_cast<double>(idx.size());
  if (!(mean > 1e-9) || !std::isfinite(mean)) return false;
  const double s = std::sqrt(2.0) / mean;
  *T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
  return true;
}

// F from the normalised system's solution f: rank 2, denormalised, unit norm.
bool RankTwoDenormalised(const Eigen::Matrix<double, 9, 1>& f, const Eigen::Matrix3d& Tc,
                         const Eigen::Matrix3d& Tp, Eigen::Matrix3d* F) {
  Eigen::Matrix3d Fn;
  Fn << f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7), f(8);
  // Rank 2 (F has 7 dof, Johansson 3.7.2): zero the smallest singular value.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(Fn, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s = svd.singularValues();
  s(2) = 0.0;
  Fn = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  *F = Tp.transpose() * Fn * Tc;
  const double n = F->norm();
  if (!(n > 0.0) || !F->allFinite()) return false;
  *F /= n;
  return true;
}

// A unit vector orthogonal to the 8 columns of M (the null vector of the 8 x
// 9 system A of a minimal sample), the last column of Q in M = QR by
// Householder reflections (M = A^T; issue 17, session 19). It replaces the
// eigenvector of A^T A's smallest eigenvalue (the over-determined path
// below), which costs a 9 x 9 eigen-decomposition per RANSAC sample and
// squares A's condition number; on a sample of rank 8 both are the same
// vector up to sign and rounding. A column with no length left is skipped
// (rank < 8: some unit vector of the null space).
Eigen::Matrix<double, 9, 1> NullVectorOf8x9(Eigen::Matrix<double, 9, 8> M) {
  double v[8][9];
  double beta[8];
  for (int j = 0; j < 8; ++j) {
    double norm2 = 0.0;
    for (int i = j; i < 9; ++i) norm2 += M(i, j) * M(i, j);
    const double norm = std::sqrt(norm2);
    const double alpha = M(j, j) > 0.0 ? -norm : norm;
    double vv = 0.0;
    for (int i = j; i < 9; ++i) {
      v[j][i] = M(i, j) - (i == j ? alpha : 0.0);
      vv += v[j][i] * v[j][i];
    }
    beta[j] = vv > 0.0 ? 2.0 / vv : 0.0;
    for (int k = j + 1; k < 8; ++k) {
      double d = 0.0;
      for (int i = j; i < 9; ++i) d += v[j][i] * M(i, k);
      d *= beta[j];
      for (int i = j; i < 9; ++i) M(i, k) -= d * v[j][i];
    }
  }
  Eigen::Matrix<double, 9, 1> q = Eigen::Matrix<double, 9, 1>::Zero();
  q(8) = 1.0;
  for (int j = 7; j >= 0; --j) {  // Q e_9 = H_0 H_1 ... H_7 e_9
    double d = 0.0;
    for (int i = j; i < 9; ++i) d += v[j][i] * q(i);
    d *= beta[j];
    for (int i = j; i < 9; ++i) q(i) -= d * v[j][i];
  }
  return q;
}

// `F_w` (optional): weight each equation by 1 / |gradient| under F_w, which
// turns the algebraic error into the Sampson (first-order geometric) error.
bool EightPoint(const std::vector<Eigen::Vector2d>& xc, const std::vector<Eigen::Vector2d>& xp,
                const std::vector<int>& idx, Eigen::Matrix3d* F,
                const Eigen::Matrix3d* F_w = nullptr) {
  if (idx.size() < 8) return false;
  Eigen::Matrix3d Tc, Tp;
  if (!Normalizer(xc, idx, &Tc) || !Normalizer(xp, idx, &Tp)) return false;
  const auto equation = [&](int i) {
    const Eigen::Vector3d a = Tc * Eigen::Vector3d(xc[i].x(), xc[i].y(), 1.0);
    const Eigen::Vector3d b = Tp * Eigen::Vector3d(xp[i].x(), xp[i].y(), 1.0);
    Eigen::Matrix<double, 9, 1> row;  // b^T F a = sum_rc b_r F_rc a_c
    row << b(0) * a(0), b(0) * a(1), b(0) * a(2), b(1) * a(0), b(1) * a(1), b(1) * a(2),
        b(2) * a(0), b(2) * a(1), b(2) * a(2);
    return row;
  };
  if (idx.size() == 8 && F_w == nullptr) {
    // A minimal sample: F is the null vector of its 8 x 9 system.
    Eigen::Matrix<double, 9, 8> At;
    for (int k = 0; k < 8; ++k) At.col(k) = equation(idx[static_cast<std::size_t>(k)]);
    const Eigen::Matrix<double, 9, 1> f = NullVectorOf8x9(At);
    if (!f.allFinite()) return false;
    return RankTwoDenormalised(f, Tc, Tp, F);
  }
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  for (int i : idx) {
    const Eigen::Matrix<double, 9, 1> row = equation(i);
    double w = 1.0;
    if (F_w != nullptr) {
      const Eigen::Vector3d pa(xc[i].x(), xc[i].y(), 1.0), pb(xp[i].x(), xp[i].y(), 1.0);
      const double g2 = (*F_w * pa).head<2>().squaredNorm() +
                        (F_w->transpose() * pb).head<2>().squaredNorm();
      if (g2 > 0.0 && std::isfinite(g2)) w = 1.0 / g2;
    }
    AtA.noalias() += w * row * row.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(AtA);
  if (es.info() != Eigen::Success) return false;
  return RankTwoDenormalised(es.eigenvectors().col(0), Tc, Tp, F);  // smallest eigenvalue
}


}  // namespace

bool FundamentalEightPoint(const std::vector<Eigen::Vector2d>& x_curr,
                           const std::vector<Eigen::Vector2d>& x_prev, Eigen::Matrix3d* F) {
  if (x_curr.size() != x_prev.size() || x_curr.size() < 8 || F == nullptr) return false;
  std::vector<int> idx(x_curr.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<int>(i);
  return EightPoint(x_curr, x_prev, idx, F);
}

namespace internal {
namespace {

class RansacFRejectorImpl final : public RansacFRejector {
 public:
  explicit RansacFRejectorImpl(const RansacFOptions& o) : options_(o) {}
  std::string name() const override { return "ransac_f"; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }
  RejectorPhase phase() const override { return RejectorPhase::kBeforeFit; }
  const RansacFStats& stats() const override { return stats_; }
  void Reset() override { stats_ = RansacFStats(); }

 private:
  // RANSAC for one combination over the active points; fills `in`.
  int Ransac(const std::vector<Eigen::Vector2d>& xc, const std::vector<Eigen::Vector2d>& xp,
             std::mt19937* rng, std::vector<std::uint8_t>* in, Eigen::Matrix3d* F_out,
             int* iterations) {
    const int n = static_cast<int>(xc.size());
    const double t = options_.threshold;
    const EpipolarPoints pts(xc, xp);
    std::vector<int> sample(8);
    int best = -1;
    Eigen::Matrix3d F_best = Eigen::Matrix3d::Zero();
    double needed = options_.max_iterations;
    int it = 0;
    for (; it < options_.max_iterations && it < needed; ++it) {
      for (int k = 0; k < 8; ++k) {  // 8 distinct indices
        for (;;) {
          const int c = static_cast<int>(UniformIndex(rng, static_cast<std::uint32_t>(n)));
          if (std::find(sample.begin(), sample.begin() + k, c) == sample.begin() + k) {
            sample[k] = c;
            break;
          }
        }
      }
      Eigen::Matrix3d F;
      if (!EightPoint(xc, xp, sample, &F)) continue;
      // Counting stops once this model cannot beat the best one (it would
      // not be kept either way).
      const int count = EpipolarInlierCountAbove(F, pts, t, best);
      if (count > best) {
        best = count;
        F_best = F;
        // Adaptive number of iterations (Fischler & Bolles): 1 - (1 - w^8)^N = p.
        const double w = static_cast<double>(count) / n;
        const double pw = std::pow(w, 8);
        needed = pw >= 1.0 ? 0.0
                 : pw <= 0.0
                     ? options_.max_iterations
                     : std::log(1.0 - options_.confidence) / std::log(1.0 - pw);
      }
    }
    *iterations = it;
    in->assign(n, 0);
    if (best < 0) {
      *F_out = Eigen::Matrix3d::Zero();
      return 0;
    }
    EpipolarInlierMask(F_best, pts, t, in->data());
    if (options_.refit) {
      // Sampson-weighted least-squares refit on all inliers, re-classify,
      // repeat while the support grows (a minimal 8-point model is noisy).
      for (int round = 0; round < 5; ++round) {
        std::vector<int> idx;
        for (int i = 0; i < n; ++i) {
          if ((*in)[i]) idx.push_back(i);
        }
        Eigen::Matrix3d F;
        if (!EightPoint(xc, xp, idx, &F, &F_best)) break;
        std::vector<std::uint8_t> in2(n);
        const int c2 = EpipolarInlierMask(F, pts, t, in2.data());
        if (c2 < best) break;  // keep the refit only when it does not lose support
        const bool grew = c2 > best;
        best = c2;
        F_best = F;
        *in = std::move(in2);
        if (!grew) break;
      }
    }
    *F_out = F_best;
    return best;
  }

  Status DoReject(const RejectionInput& input, std::vector<std::uint8_t>* inlier) override {
    const std::vector<StereoFeature>& prev = *input.prev;
    const std::vector<StereoFeature>& curr = *input.curr;
    RansacFStats& st = stats_;
    st.input_active = 0;
    st.kept = 0;
    st.tested = false;
    st.inliers.fill(0);
    st.iterations.fill(0);
    for (auto& F : st.F) F.setZero();
    std::vector<int> active;
    for (std::size_t i = 0; i < inlier->size(); ++i) {
      if ((*inlier)[i]) active.push_back(static_cast<int>(i));
    }
    st.input_active = static_cast<int>(active.size());
    st.kept = st.input_active;
    if (active.size() < 8) {  // cannot test: leave the mask alone
      ++st.too_few_frames;
      return OkStatus();
    }
    const int n = static_cast<int>(active.size());
    std::mt19937 rng(static_cast<std::uint32_t>(options_.seed));
    std::vector<int> votes(n, 0);
    std::vector<Eigen::Vector2d> xc(n), xp(n);
    std::vector<std::uint8_t> in;
    bool consensus = true;
    for (int combo = 0; combo < 4; ++combo) {
      const bool c_left = combo == 0 || combo == 2;  // current image of the pair
      const bool p_left = combo == 0 || combo == 3;  // previous image of the pair
      for (int k = 0; k < n; ++k) {
        const StereoFeature& c = curr[active[k]];
        const StereoFeature& p = prev[active[k]];
        xc[k] = c_left ? c.left.uv : c.right.uv;
        xp[k] = p_left ? p.left.uv : p.right.uv;
      }
      st.inliers[combo] = Ransac(xc, xp, &rng, &in, &st.F[combo], &st.iterations[combo]);
      if (st.inliers[combo] < options_.min_inliers) consensus = false;
      for (int k = 0; k < n; ++k) votes[k] += in[k];
    }
    if (!consensus) {
      ++st.no_consensus_frames;
      return OkStatus();
    }
    st.tested = true;
    const int need = options_.consensus == "all" ? 4 : 3;
    for (int k = 0; k < n; ++k) {
      if (votes[k] < need) (*inlier)[active[k]] = 0;
    }
    st.kept = static_cast<int>(std::count_if(votes.begin(), votes.end(),
                                             [need](int v) { return v >= need; }));
    return OkStatus();
  }

  RansacFOptions options_;
  RansacFStats stats_;
};

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<RansacFRejector>> MakeRansacFRejector(const RansacFOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<RansacFRejector>(std::make_unique<internal::RansacFRejectorImpl>(options));
}

}  // namespace vo
