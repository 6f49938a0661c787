// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// brief_stereo: Johansson 3.6 (box-restricted descriptor matching), 3.7.1
// (geometric verification: |dy| <= 15 px, depth range), 3.7.2 (epipolar
// verification with the calibrated F_l/r), 3.8.1 (optimal correction), 3.8.2
// (SVD reconstruction), 4.2 (expected geometric error).
#include "vo/stereo_matcher/brief_stereo.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

#include "core/stable_order.h"
#include "correlation/lucas_kanade.h"
#include "correlation/patch_refine.h"
#include "stereo_matcher/box_candidates.h"
#include "vo/descriptor/brief.h"
#include "vo/geometry/triangulation.h"

namespace vo {
namespace internal {
namespace {

Status CheckDescriptors(const FeatureSet& set, const char* what) {
  if (set.features.empty()) return OkStatus();
  if (set.descriptors.rows != static_cast<int>(set.features.size()) ||
      set.descriptors.cols != kBriefBytes || set.descriptors.type() != CV_8U) {
    return FailedPreconditionError(
        std::string("brief_stereo: ") + what + " need " + std::to_string(kBriefBytes) +
        "-byte CV_8U descriptors, one row per feature (got " +
        std::to_string(set.descriptors.rows) + "x" + std::to_string(set.descriptors.cols) +
        " for " + std::to_string(set.features.size()) + " features)");
  }
  return OkStatus();
}

// Features sorted by row for the box search (their rank: the position in
// that order), and the ranks bucketed by 4-px bands of rows, each band sorted
// by column, so a box (rows +- max_dy, a disparity range of columns) is found
// without scanning every feature of its rows (the matcher's hot loop). Each
// feature's column, row, descriptor row, index and rank are stored in that
// bucket order, so a box's candidates are read sequentially (issue 17,
// session 19: they were read through the rank). Bucket order: "position"
// below.
struct RowIndex {
  static constexpr double kBand = 4.0;  // px of rows per bucket
  double v_first = 0.0;  // the smallest row
  std::vector<int> bucket_start;  // bucket b's positions: [bucket_start[b], bucket_start[b + 1])
  std::vector<int> bucket_rank;   // by position: the rank, the feature's index,
  std::vector<int> bucket_index;  // column, row and descriptor row
  std::vector<double> bucket_u, bucket_v;
  std::vector<const std::uint8_t*> bucket_row;
  bool all_finite = true;  // every feature's column and row finite
  explicit RowIndex(const FeatureSet& set) {
    const std::vector<Feature2D>& f = set.features;
    std::vector<double> rows_of(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
      rows_of[i] = f[i].uv.y();
      all_finite = all_finite && f[i].uv.allFinite();
    }
    std::vector<int> order;
    StableOrder(rows_of, &order);  // std::stable_sort's order by row (core/stable_order.h)
    std::vector<double> u, v;
    u.reserve(f.size());
    v.reserve(f.size());
    for (int i : order) {
      u.push_back(f[i].uv.x());
      v.push_back(f[i].uv.y());
    }
    if (!v.empty()) v_first = v.front();
    const int n = static_cast<int>(order.size());
    std::vector<int> bucket(static_cast<std::size_t>(n));
    int nb = 0;
    for (int k = 0; k < n; ++k) {
      bucket[k] = std::max(0, Bucket(v[k]));  // a non-finite row: bucket 0, never in a box
      nb = std::max(nb, bucket[k] + 1);
    }
    bucket_rank.resize(static_cast<std::size_t>(n));
    std::iota(bucket_rank.begin(), bucket_rank.end(), 0);
    if (all_finite) {
      // Rows sorted and finite: the buckets are non-decreasing in k, so the
      // stable sort by (bucket, column) below is a stable sort by column of
      // each bucket's run.
      for (int k0 = 0; k0 < n;) {
        int k1 = k0 + 1;
        while (k1 < n && bucket[k1] == bucket[k0]) ++k1;
        StableSortIndicesByKey(u.data(), bucket_rank.data() + k0, bucket_rank.data() + k1);
        k0 = k1;
      }
    } else {
      std::stable_sort(bucket_rank.begin(), bucket_rank.end(), [&](int a, int b) {
        return bucket[a] != bucket[b] ? bucket[a] < bucket[b] : u[a] < u[b];
      });
    }
    bucket_start.assign(static_cast<std::size_t>(nb) + 1, 0);
    for (int k = 0; k < n; ++k) ++bucket_start[bucket[k] + 1];
    for (int b = 0; b < nb; ++b) bucket_start[b + 1] += bucket_start[b];
    for (int r : bucket_rank) {
      bucket_index.push_back(order[static_cast<std::size_t>(r)]);
      bucket_u.push_back(u[r]);
      bucket_v.push_back(v[r]);
      bucket_row.push_back(set.descriptors.ptr<std::uint8_t>(order[static_cast<std::size_t>(r)]));
    }
  }
  // Bucket of row y (monotone in y; v_first is the smallest row); -1 below
  // the first row or for a non-finite y, capped far above the last.
  int Bucket(double y) const {
    const double q = std::floor((y - v_first) / kBand);
    if (!(q > -1.0)) return -1;
    return q < 1e9 ? static_cast<int>(q) : 1000000000;
  }
  // The bands and their features for CollectBoxCandidates.
  BandedFeatures Banded() const {
    return {bucket_u.data(), bucket_v.data(), bucket_row.data(), bucket_start.data(), all_finite};
  }
  // The bands [*b0, *b1] holding rows [y_lo, y_hi] (empty: *b1 < *b0).
  void Bands(double y_lo, double y_hi, int* b0, int* b1) const {
    const int nb = static_cast<int>(bucket_start.size()) - 1;
    *b0 = std::max(0, Bucket(y_lo));
    *b1 = bucket_u.empty() ? -1 : std::min(nb - 1, Bucket(y_hi));
  }
};

// The best and second-best distances offered; ties go to the lowest rank (the
// first in row order), whatever order the candidates come in.
struct Best {
  int index = -1;
  int rank = -1;
  int distance = 1 << 20;
  int second = 1 << 20;
  void Offer(int j, int r, int d) {
    if (d < distance || (d == distance && r < rank)) {
      second = distance;
      distance = d;
      index = j;
      rank = r;
    } else if (d < second) {
      second = d;
    }
  }
};

class BriefStereoMatcherImpl final : public BriefStereoMatcher {
 public:
  explicit BriefStereoMatcherImpl(const BriefStereoOptions& o)
      : options_(o),
        subpixel_lk_(o.subpixel == "lk"),
        triangulate_(o.triangulation == "svd" ? &TriangulateDLT : &TriangulateDLTInhomogeneous) {}
  std::string name() const override { return "brief_stereo"; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }
  bool NeedsRightFeatures() const override { return true; }
  bool NeedsDescriptors() const override { return true; }
  const BriefStereoStats& last_stats() const override { return stats_; }
  const std::vector<double>& last_geometric_errors() const override { return errors_; }

 private:
  Status DoMatch(const FrameState& frame, const StereoCamera& camera, const FeatureSet& left,
                 std::vector<StereoFeature>* out) override {
    stats_ = BriefStereoStats();
    errors_.clear();
    stats_.left_features = static_cast<int>(left.size());
    const FeatureSet& right = frame.right_features;
    VO_RETURN_IF_ERROR(CheckDescriptors(left, "left features"));
    VO_RETURN_IF_ERROR(CheckDescriptors(right, "right features"));
    if (left.features.empty() || right.features.empty()) return OkStatus();

    // Disparity window from the depth range (eq. 3.7: d = f b / Z).
    const double fb = camera.fx * camera.baseline;
    const double d_min = fb / options_.max_depth, d_max = fb / options_.min_depth;
    const RowIndex right_rows(right), left_rows(left);

    Context ctx{frame, camera, left, right, right_rows, left_rows, d_min, d_max,
                subpixel_lk_ || options_.subpixel == "patch" ||
                    (options_.subpixel == "auto" && left.level > 0),
                camera.FundamentalLeftRight(), camera.ProjectionLeft(), camera.ProjectionRight()};
    // The left features in contiguous chunks, one task each; every feature's
    // result depends on it alone, and the chunks are joined in order, so the
    // output is the same for any number of chunks.
    const int n = static_cast<int>(left.size());
    const int chunks = TaskChunks(task_runner(), n, 64);
    std::vector<Chunk> parts(static_cast<std::size_t>(chunks));
    RunChunks(task_runner(), n, chunks, [&](int c, int begin, int end) {
      Chunk& part = parts[static_cast<std::size_t>(c)];
      part.memo.assign(right.size(), -2);
      for (int i = begin; i < end; ++i) {
        StereoFeature sf;
        double eps = 0.0;
        if (MatchOne(ctx, i, &part, &sf, &eps)) {
          part.out.push_back(sf);
          part.errors.push_back(eps);
        }
      }
    });
    double sum_dy = 0.0, sum_err = 0.0;
    for (const Chunk& part : parts) {
      stats_.no_candidate += part.stats.no_candidate;
      stats_.rejected_distance += part.stats.rejected_distance;
      stats_.rejected_ratio += part.stats.rejected_ratio;
      stats_.rejected_left_right += part.stats.rejected_left_right;
      stats_.rejected_subpixel += part.stats.rejected_subpixel;
      stats_.rejected_epipolar += part.stats.rejected_epipolar;
      stats_.rejected_triangulation += part.stats.rejected_triangulation;
      for (std::size_t k = 0; k < part.out.size(); ++k) {
        out->push_back(part.out[k]);
        errors_.push_back(part.errors[k]);
        sum_dy += std::abs(part.out[k].left.uv.y() - part.out[k].right.uv.y());
        sum_err += part.errors[k];
      }
    }
    stats_.accepted = static_cast<int>(out->size());
    if (!out->empty()) {
      stats_.mean_abs_dy = sum_dy / out->size();
      stats_.mean_geometric_error = sum_err / out->size();
    }
    return OkStatus();
  }

  // What every feature's match reads.
  struct Context {
    const FrameState& frame;
    const StereoCamera& camera;
    const FeatureSet& left;
    const FeatureSet& right;
    const RowIndex& right_rows;
    const RowIndex& left_rows;
    double d_min, d_max;
    bool subpixel;
    Eigen::Matrix3d F;
    Eigen::Matrix<double, 3, 4> Pl, Pr;
  };
  // One task's buffers, counts and results.
  struct Chunk {
    std::vector<int> cand_pos, dist, memo;  // memo: best left of right j (-2: not yet)
    std::vector<const std::uint8_t*> cand_rows;
    BriefStereoStats stats;
    std::vector<StereoFeature> out;
    std::vector<double> errors;
  };

  // The best match of (x, y) among `rows`' features in its box (same row
  // +- max_dy, disparity in [d_min, d_max]); `left_side`: (x, y) is a left
  // feature and the candidates right ones (d = x - u), else d = u - x.
  Best BestIn(const Context& ctx, const RowIndex& rows, double x, double y,
              const std::uint8_t* desc, bool left_side, Chunk* part) const {
    // A box holds each position at most once, so at most rows.size() of them.
    const std::size_t cap = rows.bucket_u.size();
    if (part->cand_pos.size() < cap) {
      part->cand_pos.resize(cap);
      part->cand_rows.resize(cap);
      part->dist.resize(cap);
    }
    int* pos = part->cand_pos.data();
    const std::uint8_t** cand = part->cand_rows.data();
    BoxQuery q;
    q.x = x;
    q.y = y;
    q.left_side = left_side;
    q.d_min = ctx.d_min;
    q.d_max = ctx.d_max;
    q.max_dy = options_.max_dy;
    rows.Bands(y - options_.max_dy, y + options_.max_dy, &q.b0, &q.b1);
    const int n = CollectBoxCandidates(rows.Banded(), q, pos, cand);
    int* dist = part->dist.data();
    HammingDistances(desc, cand, n, dist);
    // Best::Offer over the candidates in any order gives the one of least
    // (distance, rank) and the least distance of the others: found here
    // without its branches.
    Best b;
    if (n == 0) return b;
    std::int64_t best_key = std::numeric_limits<std::int64_t>::max();
    int best_c = 0;
    for (int c = 0; c < n; ++c) {
      const std::int64_t key =
          (static_cast<std::int64_t>(dist[c]) << 32) | rows.bucket_rank[pos[c]];
      best_c = key < best_key ? c : best_c;
      best_key = std::min(best_key, key);
    }
    int second = b.second;
    for (int c = 0; c < n; ++c) second = c == best_c ? second : std::min(second, dist[c]);
    b.index = rows.bucket_index[pos[best_c]];
    b.rank = rows.bucket_rank[pos[best_c]];
    b.distance = dist[best_c];
    b.second = second;
    return b;
  }

  int BestLeftFor(const Context& ctx, int j, Chunk* part) const {
    int& m = part->memo[static_cast<std::size_t>(j)];
    if (m != -2) return m;
    const Eigen::Vector2d& r = ctx.right.features[j].uv;
    return m = BestIn(ctx, ctx.left_rows, r.x(), r.y(), ctx.right.descriptors.ptr<std::uint8_t>(j),
                      false, part)
                   .index;
  }

  // Left feature i's stereo feature and its eq. 4.2 error; false (and the
  // reason counted in part->stats) when it has none.
  bool MatchOne(const Context& ctx, int i, Chunk* part, StereoFeature* out, double* eps) const {
    BriefStereoStats& stats = part->stats;
    const Eigen::Vector2d& l = ctx.left.features[i].uv;
    const Best b = BestIn(ctx, ctx.right_rows, l.x(), l.y(),
                          ctx.left.descriptors.ptr<std::uint8_t>(i), true, part);
    if (b.index < 0) {
      ++stats.no_candidate;
      return false;
    }
    if (b.distance > options_.max_distance) {
      ++stats.rejected_distance;
      return false;
    }
    if (options_.ratio < 1.0 && b.second < (1 << 20) && b.distance > options_.ratio * b.second) {
      ++stats.rejected_ratio;
      return false;
    }
    if (options_.left_right_check && BestLeftFor(ctx, b.index, part) != i) {
      ++stats.rejected_left_right;
      return false;
    }
    const StereoCamera& camera = ctx.camera;
    const Feature2D& fl = ctx.left.features[i];
    Feature2D fr = ctx.right.features[b.index];
    if (ctx.subpixel) {
      // Along the left's row (rectified): the right position of the left's patch.
      const Eigen::Vector2d guess(fr.uv.x(), fl.uv.y());
      Eigen::Vector2d r;
      const bool ok = subpixel_lk_
                          ? RefineMatchLucasKanade(ctx.frame.left(), fl.uv, ctx.frame.right(),
                                                   guess, options_.subpixel_window,
                                                   options_.subpixel_search,
                                                   kMatchLucasKanadeIterations, &r)
                          : RefineByPatchSsd(ctx.frame.left(), fl.uv, ctx.frame.right(), guess,
                                             options_.subpixel_window, options_.subpixel_search,
                                             0, &r);
      if (!ok) {
        ++stats.rejected_subpixel;
        return false;
      }
      r.y() = fl.uv.y();  // rectified: the row is the left's (lk moves in 2-D)
      fr.uv = r;
    }
    // Epipolar verification (3.7.2): x_r^T F_l/r x_l ~ 0, as a distance in px.
    if (!(EpipolarDistance(ctx.F, fl.uv, fr.uv) <= options_.epipolar_threshold)) {
      ++stats.rejected_epipolar;
      return false;
    }
    OptimalCorrectionOptions copt;
    copt.max_iterations = options_.correction_iterations;
    const OptimalCorrectionResult c = KanataniCorrection(ctx.F, fl.uv, fr.uv, copt);
    Eigen::Vector3d p;
    if (!c.converged || !triangulate_(ctx.Pl, ctx.Pr, c.x1, c.x2, &p) || !(p.z() > 0.0)) {
      ++stats.rejected_triangulation;
      return false;
    }
    StereoFeature& sf = *out;
    const double s2 = options_.pixel_sigma * options_.pixel_sigma;
    sf.left = fl;
    sf.right = fr;
    sf.left.covariance = sf.right.covariance = Eigen::Matrix2d::Identity() * s2;
    sf.right.track_id = fl.track_id;
    sf.right.age = fl.age;
    sf.p_cam = p;
    sf.left_index = i;
    sf.right_index = b.index;
    sf.track_id = fl.track_id;
    *eps = ExpectedGeometricError(camera.fx, camera.baseline, c.x1.x() - c.x2.x(),
                                  (fl.uv - c.x1).norm(), (fr.uv - c.x2).norm());
    Eigen::Matrix3d S;
    if (!RectifiedTriangulationCovariance(camera, c.x1, c.x2, options_.pixel_sigma, &S)) {
      ++stats.rejected_triangulation;
      return false;
    }
    if (options_.covariance == "expected_error") {
      const double lat = options_.pixel_sigma * p.z() / camera.fx;
      const double sz = std::max(*eps, std::sqrt(S(2, 2)));
      S = Eigen::Vector3d(lat * lat, lat * lat, sz * sz).asDiagonal();
    }
    sf.covariance = S;
    return true;
  }

  BriefStereoOptions options_;
  bool subpixel_lk_;  // options_.subpixel == "lk", decided once
  // options_.triangulation, chosen once: TriangulateDLT or its inhomogeneous solve.
  bool (*triangulate_)(const Eigen::Matrix<double, 3, 4>&, const Eigen::Matrix<double, 3, 4>&,
                       const Eigen::Vector2d&, const Eigen::Vector2d&, Eigen::Vector3d*);
  BriefStereoStats stats_;
  std::vector<double> errors_;
};

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<BriefStereoMatcher>> MakeBriefStereoMatcher(
    const BriefStereoOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<BriefStereoMatcher>(
      std::make_unique<internal::BriefStereoMatcherImpl>(options));
}

}  // namespace vo
