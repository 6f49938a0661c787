// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// brief_temporal: Johansson 3.6 (match in time within a box) and 3.7.1
// (geometric verification in time: <= 50 px), linking all four images.
#include "vo/tracker/brief_temporal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "core/stable_order.h"
#include "correlation/lucas_kanade.h"
#include "correlation/patch_refine.h"
#include "vo/descriptor/brief.h"
#include "vo/geometry/prediction.h"

namespace vo {
namespace internal {
namespace {

const std::uint8_t* Row(const FeatureSet& set, int index) {
  return set.descriptors.ptr<std::uint8_t>(index);
}

Status CheckFrame(const FrameState& f, bool need_right, const char* what) {
  auto check_set = [&](const FeatureSet& s, const char* side) -> Status {
    if (s.descriptors.empty()) return OkStatus();
    if (s.descriptors.cols != kBriefBytes || s.descriptors.type() != CV_8U) {
      return FailedPreconditionError(std::string("brief_temporal: ") + what + " " + side +
                                     " descriptors are not 32-byte CV_8U rows");
    }
    return OkStatus();
  };
  VO_RETURN_IF_ERROR(check_set(f.left_features, "left"));
  VO_RETURN_IF_ERROR(check_set(f.right_features, "right"));
  for (std::size_t k = 0; k < f.stereo.size(); ++k) {
    const StereoFeature& s = f.stereo[k];
    const bool left_ok = s.left_index >= 0 && s.left_index < f.left_features.descriptors.rows;
    const bool right_ok = s.right_index >= 0 && s.right_index < f.right_features.descriptors.rows;
    if (!left_ok || (need_right && !right_ok)) {
      return FailedPreconditionError(std::string("brief_temporal: ") + what + " stereo feature " +
                                     std::to_string(k) + " has no descriptor (left_index " +
                                     std::to_string(s.left_index) + ", right_index " +
                                     std::to_string(s.right_index) + "; descriptor rows " +
                                     std::to_string(f.left_features.descriptors.rows) + "/" +
                                     std::to_string(f.right_features.descriptors.rows) + ")");
    }
  }
  return OkStatus();
}

// The current frame's stereo features sorted by left row, with their left and
// right positions and descriptor rows in that order (the candidate scan's data,
// contiguous).
struct CurrentByRow {
  std::vector<int> order;
  std::vector<double> lu, lv, ru, rv;
  std::vector<const std::uint8_t*> left_rows, right_rows;
  CurrentByRow(const FrameState& curr, bool with_right) {
    const std::vector<StereoFeature>& s = curr.stereo;
    std::vector<double> rows_of(s.size());
    for (std::size_t j = 0; j < s.size(); ++j) rows_of[j] = s[j].left.uv.y();
    StableOrder(rows_of, &order);  // std::stable_sort's order by row (core/stable_order.h)
    for (int j : order) {
      lu.push_back(s[j].left.uv.x());
      lv.push_back(s[j].left.uv.y());
      ru.push_back(s[j].right.uv.x());
      rv.push_back(s[j].right.uv.y());
      left_rows.push_back(Row(curr.left_features, s[j].left_index));
      right_rows.push_back(with_right ? Row(curr.right_features, s[j].right_index) : nullptr);
    }
  }
  std::pair<std::size_t, std::size_t> Range(double lo, double hi) const {
    return {static_cast<std::size_t>(std::lower_bound(lv.begin(), lv.end(), lo) - lv.begin()),
            static_cast<std::size_t>(std::upper_bound(lv.begin(), lv.end(), hi) - lv.begin())};
  }
};

class BriefTemporalTracker final : public Tracker {
 public:
  explicit BriefTemporalTracker(const BriefTemporalOptions& o)
      : options_(o),
        refine_(Parse(o.refine)),
        slow_refine_(Parse(o.slow_refine)),
        refine_right_(ParseRight(o.refine_right)) {}
  std::string name() const override { return "brief_temporal"; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }
  TrackerMode mode() const override { return TrackerMode::kMatchStereoFeatures; }
  bool NeedsDescriptors() const override { return true; }

 private:
  Status DoTrack(const TrackingInput& input, TrackingOutput* out) override {
    const FrameState& prev = *input.prev;
    const FrameState& curr = *input.curr;
    const StereoCamera& cam = *input.camera;
    const bool right = options_.check_right;
    VO_RETURN_IF_ERROR(CheckFrame(prev, right, "previous frame"));
    VO_RETURN_IF_ERROR(CheckFrame(curr, right, "current frame"));
    const int np = static_cast<int>(prev.stereo.size());
    const int nc = static_cast<int>(curr.stereo.size());
    if (np == 0 || nc == 0) return OkStatus();

    // Box centres: the previous positions, or their predicted projections.
    const Eigen::Isometry3d T_curr_prev = input.T_prev_curr_predicted.inverse();
    std::vector<Eigen::Vector2d> cl(np), cr(np);
    std::vector<Eigen::Vector2d> half(np, Eigen::Vector2d::Constant(options_.max_displacement));
    for (int i = 0; i < np; ++i) {
      const StereoFeature& s = prev.stereo[i];
      cl[i] = s.left.uv;
      cr[i] = s.right.uv;
      if (options_.use_prediction) {
        const Eigen::Vector3d p = T_curr_prev * s.p_cam;
        if (p.z() > 1e-6 && p.allFinite()) {
          // Shift the measured position by the predicted image motion of p_cam
          // (keeps the measurement's sub-pixel offset from the corrected point).
          cl[i] += cam.ProjectLeft(p) - cam.ProjectLeft(s.p_cam);
          cr[i] += cam.ProjectRight(p) - cam.ProjectRight(s.p_cam);
          if (options_.box_sigma_multiplier > 0.0) {
            half[i] = BoxHalf(
                PredictedPixelCovariance(s, p, T_curr_prev, input.prediction_covariance, cam));
          }
        }
      }
    }
    const bool slow = SlowFrame(prev, curr, input);
    const Remeasure method = RefineMethod(prev, curr, slow);
    const bool refine = method != Remeasure::kNone;
    const bool refine_right =
        refine && (refine_right_ == RightRemeasure::kAll ||
                   (refine_right_ == RightRemeasure::kSlow && SlowStep(input)));
    constexpr int kNone = std::numeric_limits<int>::max();
    std::vector<int> best_j(np, -1), best_cost(np, kNone), second_cost(np, kNone);
    std::vector<int> best_i_for_j(nc, -1), best_cost_for_j(nc, kNone);
    const CurrentByRow rows(curr, right);
    // The previous features in contiguous chunks of i, one task each: a
    // feature's best and second-best are its own; each chunk keeps its own
    // best i per j, and the chunks are merged in order with a strict <, so
    // ties still go to the lowest i and the result is the same for any
    // number of chunks (integer costs).
    const int chunks = TaskChunks(task_runner(), np, 64);
    std::vector<ChunkBest> parts(static_cast<std::size_t>(chunks));
    RunChunks(task_runner(), np, chunks, [&](int c, int begin, int end) {
      ChunkBest& part = parts[static_cast<std::size_t>(c)];
      part.best_i_for_j.assign(static_cast<std::size_t>(nc), -1);
      part.best_cost_for_j.assign(static_cast<std::size_t>(nc), kNone);
      for (int i = begin; i < end; ++i) {
        SearchBox(prev, rows, i, cl[i], cr[i], half[i], &best_j[i], &best_cost[i],
                  &second_cost[i], &part);
      }
    });
    for (const ChunkBest& part : parts) {
      for (int j = 0; j < nc; ++j) {
        if (part.best_cost_for_j[j] < best_cost_for_j[j]) {
          best_cost_for_j[j] = part.best_cost_for_j[j];
          best_i_for_j[j] = part.best_i_for_j[j];
        }
      }
    }
    for (int i = 0; i < np; ++i) {
      const int j = best_j[i];
      if (j < 0) continue;
      if (options_.ratio < 1.0 && second_cost[i] != kNone &&
          best_cost[i] > options_.ratio * second_cost[i]) {
        continue;
      }
      if (options_.mutual && best_i_for_j[j] != i) continue;
      Eigen::Vector2d offset = Eigen::Vector2d::Zero();
      if (refine && !Refine(prev, curr, i, j, method, false, &offset)) continue;
      // refine_right (header): the right patch re-found too; where that fails
      // the right observation moves with the left (the disparity kept).
      Eigen::Vector2d right_offset = offset;
      if (refine_right && !Refine(prev, curr, i, j, method, true, &right_offset)) {
        right_offset = offset;
      }
      TemporalMatch m;
      m.prev = i;
      m.curr = j;
      out->matches.push_back(m);
      if (refine) out->curr_offset.push_back(offset);
      if (refine_right) out->curr_right_offset.push_back(right_offset);
    }
    return OkStatus();
  }

  // One task's scratch and its best previous feature per current one.
  struct ChunkBest {
    std::vector<int> cand, dist_l, dist_r;
    std::vector<const std::uint8_t*> cand_l, cand_r;
    std::vector<int> best_i_for_j, best_cost_for_j;
  };

  // Previous feature i against the current features in its box(es) around
  // (cl, cr) of half size `half`: its best match and costs, and the chunk's
  // best i per j (i runs in index order within a chunk).
  void SearchBox(const FrameState& prev, const CurrentByRow& rows, int i,
                 const Eigen::Vector2d& cl, const Eigen::Vector2d& cr,
                 const Eigen::Vector2d& half, int* best_j, int* best_cost, int* second_cost,
                 ChunkBest* part) const {
    const bool right = options_.check_right;
    const double bx = half.x(), by = half.y();
    const StereoFeature& a = prev.stereo[static_cast<std::size_t>(i)];
    // Candidates: the current features in i's box(es), found by row (the
    // search range is widened by 1 px and the box tested exactly below).
    const auto [lo, hi] = rows.Range(cl.y() - by - 1.0, cl.y() + by + 1.0);
    part->cand.clear();
    part->cand_l.clear();
    part->cand_r.clear();
    for (std::size_t k = lo; k < hi; ++k) {
      if (std::abs(rows.lu[k] - cl.x()) > bx || std::abs(rows.lv[k] - cl.y()) > by) continue;
      if (right && (std::abs(rows.ru[k] - cr.x()) > bx || std::abs(rows.rv[k] - cr.y()) > by)) {
        continue;
      }
      part->cand.push_back(rows.order[k]);
      part->cand_l.push_back(rows.left_rows[k]);
      if (right) part->cand_r.push_back(rows.right_rows[k]);
    }
    const int n = static_cast<int>(part->cand.size());
    part->dist_l.resize(part->cand.size());
    HammingDistances(Row(prev.left_features, a.left_index), part->cand_l.data(), n,
                     part->dist_l.data());
    if (right) {
      part->dist_r.resize(part->cand.size());
      HammingDistances(Row(prev.right_features, a.right_index), part->cand_r.data(), n,
                       part->dist_r.data());
    }
    for (int k = 0; k < n; ++k) {
      const int j = part->cand[k];
      const int dl = part->dist_l[k];
      if (dl > options_.max_distance) continue;
      int cost = dl;
      if (right) {
        const int dr = part->dist_r[k];
        if (dr > options_.max_distance) continue;
        cost += dr;
      }
      // Candidates come in row order; ties go to the lowest j, as in a scan
      // over all j in index order.
      if (cost < *best_cost || (cost == *best_cost && j < *best_j)) {
        *second_cost = *best_cost;
        *best_cost = cost;
        *best_j = j;
      } else if (cost < *second_cost) {
        *second_cost = cost;
      }
      if (cost < part->best_cost_for_j[j]) {  // ties go to the lowest i
        part->best_cost_for_j[j] = cost;
        part->best_i_for_j[j] = i;
      }
    }
  }

  // How a match is re-measured: `refine` / `slow_refine` (header), parsed once.
  enum class Remeasure { kNone, kPatch, kLk, kAuto };
  static Remeasure Parse(const std::string& s) {
    if (s == "patch") return Remeasure::kPatch;
    if (s == "lk") return Remeasure::kLk;
    if (s == "auto") return Remeasure::kAuto;
    return Remeasure::kNone;
  }

  // Whether the right observation is re-measured too: `refine_right` (header).
  enum class RightRemeasure { kNone, kSlow, kAll };
  static RightRemeasure ParseRight(const std::string& s) {
    if (s == "slow") return RightRemeasure::kSlow;
    if (s == "all") return RightRemeasure::kAll;
    return RightRemeasure::kNone;
  }

  // Corners from above pyramid level 0 in either frame (FeatureSet::level).
  static bool Blurred(const FrameState& prev, const FrameState& curr) {
    return prev.left_features.level > 0 || curr.left_features.level > 0;
  }

  // A measured predicted step under slow_step (header). A zero-motion guess
  // (the first frame, a recovery) knows nothing of the speed.
  bool SlowStep(const TrackingInput& input) const {
    const bool measured = input.prediction_source == PredictionSource::kConstantVelocity ||
                          input.prediction_source == PredictionSource::kPrior;
    return measured && input.T_prev_curr_predicted.translation().norm() < options_.slow_step;
  }

  // slow_refine's frame (header): a slow step and both frames sharp.
  bool SlowFrame(const FrameState& prev, const FrameState& curr,
                 const TrackingInput& input) const {
    return slow_refine_ != Remeasure::kNone && !Blurred(prev, curr) && SlowStep(input);
  }

  // The frame's re-measurement (header): kNone, kPatch or kLk.
  Remeasure RefineMethod(const FrameState& prev, const FrameState& curr, bool slow) const {
    if (slow) return slow_refine_;
    if (refine_ == Remeasure::kAuto) {
      return Blurred(prev, curr) ? Remeasure::kPatch : Remeasure::kNone;
    }
    return refine_;
  }

  // refine "patch" / "lk" (header): where the previous feature i's patch lies
  // in the current image of the same side near match j's corner, as an offset
  // from it; `right` picks the right images (refine_right).
  bool Refine(const FrameState& prev, const FrameState& curr, int i, int j, Remeasure method,
              bool right, Eigen::Vector2d* offset) const {
    const StereoFeature& p = prev.stereo[static_cast<std::size_t>(i)];
    const StereoFeature& q = curr.stereo[static_cast<std::size_t>(j)];
    const Eigen::Vector2d& from = right ? p.right.uv : p.left.uv;
    const Eigen::Vector2d& guess = right ? q.right.uv : q.left.uv;
    const cv::Mat& ref = right ? prev.right() : prev.left();
    const cv::Mat& img = right ? curr.right() : curr.left();
    Eigen::Vector2d found;
    const bool ok =
        method == Remeasure::kLk
            ? RefineMatchLucasKanade(ref, from, img, guess, options_.refine_window,
                                     options_.refine_search, kMatchLucasKanadeIterations, &found)
            : RefineByPatchSsd(ref, from, img, guess, options_.refine_window,
                               options_.refine_search, options_.refine_search, &found);
    if (!ok) return false;
    *offset = found - guess;
    return true;
  }

  // Half box per axis from a predicted pixel covariance (header).
  Eigen::Vector2d BoxHalf(const Eigen::Matrix2d& S) const {
    Eigen::Vector2d h;
    for (int a = 0; a < 2; ++a) {
      const double var = S(a, a);
      const double k = std::isfinite(var) && var >= 0.0
                           ? options_.box_sigma_multiplier * std::sqrt(var)
                           : options_.max_box_half;
      h[a] = std::clamp(k, options_.max_displacement, options_.max_box_half);
    }
    return h;
  }

  BriefTemporalOptions options_;
  Remeasure refine_, slow_refine_;  // options_.refine / slow_refine, parsed
  RightRemeasure refine_right_;     // options_.refine_right, parsed
};

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<Tracker>> MakeBriefTemporalTracker(const BriefTemporalOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<Tracker>(std::make_unique<internal::BriefTemporalTracker>(options));
}

}  // namespace vo
