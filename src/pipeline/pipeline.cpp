// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <utility>

#include "pipeline/fit_loop.h"
#include "pipeline/front_end.h"
#include "pipeline/image_motion.h"
#include "pipeline/motion_predictor.h"
#include "pipeline/stage_call.h"
#include "pipeline/stationary_test.h"
#include "pipeline/stereo_order.h"
#include "pipeline/track_store.h"
#include "vo/geometry/so3.h"
#include "vo/geometry/world_covariance.h"
#include "vo/plugin.h"
#include "vo/refiner/none.h"
#include "vo/registry.h"

namespace vo {

Status PipelineOptions::Validate() const {
  VO_VALIDATE(min_inliers >= 3, "min_inliers", min_inliers);
  VO_VALIDATE(max_refits >= 0 && max_refits <= 20, "max_refits", max_refits);
  VO_VALIDATE(refit_guard >= 0.0 && std::isfinite(refit_guard), "refit_guard", refit_guard);
  VO_VALIDATE(fallback == "constant_velocity" || fallback == "identity" || fallback == "prior",
              "fallback", fallback);
  VO_VALIDATE(prediction == "constant_velocity" || prediction == "identity", "prediction",
              prediction);
  VO_VALIDATE(max_track_age >= 0, "max_track_age", max_track_age);
  VO_VALIDATE(acquire_ratio >= 0.0 && acquire_ratio <= 1.0, "acquire_ratio", acquire_ratio);
  VO_VALIDATE(hypothesis_gate > 0.0, "hypothesis_gate", hypothesis_gate);
  VO_VALIDATE(weak_support_inliers >= 0, "weak_support_inliers", weak_support_inliers);
  VO_VALIDATE(retrack_gap_px > 0.0, "retrack_gap_px", retrack_gap_px);
  VO_VALIDATE(max_retracks >= 0 && max_retracks <= 5, "max_retracks", max_retracks);
  VO_VALIDATE(stationary_gate >= 0.0 && std::isfinite(stationary_gate), "stationary_gate",
              stationary_gate);
  VO_VALIDATE(stationary_points == "fit" || stationary_points == "before_fit",
              "stationary_points", stationary_points);
  VO_VALIDATE(world_scale_sigma >= 0.0 && world_scale_sigma < 0.5, "world_scale_sigma",
              world_scale_sigma);
  VO_VALIDATE(blur_floor >= 0.0 && blur_floor <= 10.0, "blur_floor", blur_floor);
  VO_VALIDATE(world_rotation_sigma >= 0.0 && world_rotation_sigma < 0.01,
              "world_rotation_sigma", world_rotation_sigma);
  VO_VALIDATE(threads >= 1 && threads <= 64, "threads", threads);
  return OkStatus();
}

namespace {

// A stage name and options node as written in a config.
struct StageSpec {
  std::string name;
  ConfigNode options;
};

Status ReadStageSpec(const ConfigNode& node, StageSpec* spec) {
  if (node.IsString()) return node.AsString(&spec->name);
  if (!node.IsMap()) {
    return InvalidArgumentError(node.Where() +
                                ": expected a stage name or a map {name: …, options: {…}}");
  }
  for (const std::string& key : node.Keys()) {
    if (key != "name" && key != "options") {
      return InvalidArgumentError(node.Where(key) + ": unknown key '" + key +
                                  "' (known keys: name, options)");
    }
  }
  if (!node.Has("name")) return InvalidArgumentError(node.Where() + ": missing key 'name'");
  VO_RETURN_IF_ERROR(node.Get("name", &spec->name));
  spec->options = node["options"];
  return OkStatus();
}

template <typename StageT>
Status CreateStage(const ConfigNode& node, std::unique_ptr<StageT>* out) {
  StageSpec spec;
  VO_RETURN_IF_ERROR(ReadStageSpec(node, &spec));
  StatusOr<std::unique_ptr<StageT>> stage = Registry<StageT>::Create(spec.name, spec.options);
  if (!stage.ok()) {
    // Option errors already say "<file>: <key path>"; others (unknown name)
    // get the stage's location.
    const Status& st = stage.status();
    if (!node.file().empty() && st.message().rfind(node.file() + ":", 0) == 0) return st;
    return st.WithContext(node.Where());
  }
  *out = std::move(stage).value();
  return OkStatus();
}

struct CameraOptions {
  StereoCamera c;
  template <class V>
  void ForEachField(V& v) {
    v("fx", c.fx);
    v("fy", c.fy);
    v("cx", c.cx);
    v("cy", c.cy);
    v("baseline", c.baseline);
    v("width", c.width);
    v("height", c.height);
  }
  Status Validate() const { return c.Validate(); }
};

}  // namespace

// ---------------------------------------------------------------------------
// Pipeline::Impl

struct Pipeline::Impl {
  PipelineOptions options;
  /// `threads:`; every stage and front end holds a pointer to it.
  std::unique_ptr<TaskRunner> task_runner;
  std::vector<internal::HeadFrontEnd> heads;
  std::vector<std::unique_ptr<MotionSolver>> solvers;
  std::unique_ptr<Refiner> refiner;  ///< never null ("none" by default)
  std::vector<std::string> plugins;
  internal::MotionPredictor predictor;
  /// The back end's window (off when refiner->window_frames() == 0) and the
  /// frame the next one links to (the last frame that was not a duplicate).
  internal::TrackStore tracks;
  WindowFrame prev_frame;
  internal::ImageMotionEstimator image_motion;

  bool has_prev = false;
  bool last_success = false;  ///< the previous frame succeeded
  /// MotionProblem::frame_sequence of the frame being processed (-1 before
  /// the first) and the number of chain solves it has had (refit flag).
  std::int64_t frame_sequence = -1;
  int solves_this_frame = 0;
  Eigen::Isometry3d T_world_curr = Eigen::Isometry3d::Identity();
  WorldCovarianceChain world_covariance;

  // Per-frame working state (members so their buffers are reused).
  struct FrameWork {
    std::vector<internal::MotionHypothesis> hypotheses;  ///< tried, in order
    std::vector<internal::TrackAttempt> best, trial;     ///< per head
    int best_inliers = -1;
    bool have_shift = false;
    internal::ImageShift shift;
    std::vector<StereoFeature> P, Q;
    std::vector<std::uint8_t> inlier;
    /// The inliers the fit started from (before the kAfterFit rejectors,
    /// which select by the fitted motion): the stationary test's points
    /// with stationary_points "before_fit" (kept only then).
    std::vector<std::uint8_t> inlier_before_fit;
    std::vector<std::size_t> head_offset;
    MotionEstimate estimate;
    /// The motion the best attempt was tracked under (the winning
    /// hypothesis, or the fitted motion of an adopted retrack).
    Eigen::Isometry3d tracked_motion = Eigen::Isometry3d::Identity();
    void Clear() {
      hypotheses.clear();
      best.clear();
      best_inliers = -1;
      have_shift = false;
      tracked_motion.setIdentity();
    }
  } w;

  StatusOr<MotionResult> Process(const std::vector<StereoFrame>& frames);
  /// Takes the runner and hands it to every stage and front end.
  void ShareTaskRunner(std::unique_ptr<TaskRunner> runner) {
    task_runner = std::move(runner);
    const TaskRunner* r = task_runner.get();
    for (internal::HeadFrontEnd& h : heads) {
      h.tasks = r;
      h.detector->SetTaskRunner(r);
      h.matcher->SetTaskRunner(r);
      h.tracker->SetTaskRunner(r);
      for (auto& rejector : h.rejectors) rejector->SetTaskRunner(r);
    }
    for (auto& solver : solvers) solver->SetTaskRunner(r);
    refiner->SetTaskRunner(r);
  }
  Status ValidateFrames(const std::vector<StereoFrame>& frames) const;
  MotionResult Duplicate(const StereoFrame& frame, internal::Clock::time_point t_frame) const;
  void Succeed(MotionResult* result);
  void Fail(const Status& failure, const MotionPrior& prior, bool frozen, MotionResult* result);
  // "; ... swapped?" when the current pair looks swapped (stereo_order.h), else "".
  std::string SwappedStereoHint() const;
  struct Repeats {
    bool duplicate = false;  ///< every image equals the previous frame's
    std::string frozen;      ///< non-empty: why a camera looks frozen
  };
  Repeats CompareWithPrevious(const std::vector<StereoFrame>& frames) const;
  MotionResult Bootstrap(std::int64_t frame_index, internal::Clock::time_point t_frame);
  const internal::ImageShift& Shift();
  int AttemptAll(const internal::MotionHypothesis& h, std::vector<internal::TrackAttempt>* attempts);
  Status Acquire(const MotionPrior& prior, MotionResult* result);
  void Fuse(const std::vector<internal::TrackAttempt>& attempts);
  Status Fit(const MotionPrior& prior, std::vector<StageSummary>* summaries);
  double PredictionGapPx() const;
  bool Retrack(const MotionPrior& prior, MotionResult* result);
  Status CommitAll(MotionResult* result);
  Status CheckPlausible(const MotionPrior& prior, int inliers);
  void DecideStationary(MotionResult* result);
  void RefineModels();
  void Integrate(MotionResult* result, internal::Clock::time_point t_frame);
  void RunBackEnd(MotionResult* result);
  void RecordTracks(const WindowFrame& curr);
  void RefineWindow(MotionResult* result);
  void Reset() {
    for (internal::HeadFrontEnd& h : heads) h.Reset();
    has_prev = false;
    last_success = false;
    frame_sequence = -1;
    T_world_curr.setIdentity();
    world_covariance.Reset();
    predictor.Reset();
    for (auto& s : solvers) s->Reset();
    refiner->Reset();
    tracks.Clear();
    prev_frame = WindowFrame();
  }
};

namespace {

int CountInliers(const std::vector<std::uint8_t>& inlier) {
  return static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
}

// A head's failure names the head ("[k]") after the reason.
Status Tagged(const Status& st, const std::string& tag) {
  if (st.ok() || tag.empty()) return st;
  return Status(st.code(), st.message() + tag);
}

void Append(std::vector<StageSummary>* to, std::vector<StageSummary>* from) {
  for (StageSummary& s : *from) to->push_back(std::move(s));
  from->clear();
}

}  // namespace

namespace {

// Share of the pixels an image must change by for its partner's repeat to
// count as a frozen camera.
constexpr double kFrozenMinChangedShare = 0.001;

// Whether two images are equal pixel for pixel (what cv::norm(a, b, NORM_INF)
// == 0 says), row by row with an early exit: a moving camera's images differ
// in the first row, and the full-image norm was ~0.4 ms per image (session 12).
bool SameImage(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  const std::size_t bytes = static_cast<std::size_t>(a.cols) * a.elemSize();
  for (int v = 0; v < a.rows; ++v) {
    if (std::memcmp(a.ptr(v), b.ptr(v), bytes) != 0) return false;
  }
  return true;
}

double ChangedPixels(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::compare(a, b, diff, cv::CMP_NE);
  return static_cast<double>(cv::countNonZero(diff)) / static_cast<double>(a.total());
}

}  // namespace

Pipeline::Impl::Repeats Pipeline::Impl::CompareWithPrevious(
    const std::vector<StereoFrame>& frames) const {
  // Each image is compared with the previous one once. Every image repeated
  // is a duplicated pair. A camera that repeats its previous image while its
  // partner's image changed is frozen: its stereo geometry is wrong, so the
  // frame fails and the head restarts from the next frame.
  Repeats r;
  if (!has_prev) return r;
  r.duplicate = true;
  for (std::size_t k = 0; k < heads.size(); ++k) {
    const internal::HeadFrontEnd& h = heads[k];
    if (h.prev.left_pyramid.empty() || h.prev.right_pyramid.empty()) {
      r.duplicate = false;
      continue;
    }
    const bool same_left = SameImage(frames[k].left, h.prev.left());
    const bool same_right = SameImage(frames[k].right, h.prev.right());
    r.duplicate = r.duplicate && same_left && same_right;
    // The other image must have changed by more than a few pixels: a camera
    // that barely moves (a car starting from a stop) can repeat one
    // noise-free image exactly while a handful of the other's pixels flip.
    if (r.frozen.empty() && same_left != same_right &&
        ChangedPixels(same_left ? frames[k].right : frames[k].left,
                      same_left ? h.prev.right() : h.prev.left()) > kFrozenMinChangedShare) {
      r.frozen = std::string(same_left ? "left" : "right") +
                 " image identical to the previous frame's while the other changed (camera "
                 "frozen?)" + h.tag;
    }
  }
  return r;
}

MotionResult Pipeline::Impl::Bootstrap(std::int64_t frame_index,
                                       internal::Clock::time_point t_frame) {
  MotionResult result;
  result.frame_index = frame_index;
  for (internal::HeadFrontEnd& h : heads) {
    (void)h.Bootstrap(&result.stages);  // a failed stage leaves no features: reported next frame
    result.num_features += static_cast<int>(h.curr.stereo.size());
    h.EndFrame();
  }
  result.success = true;
  result.covariance.setZero();
  result.covariance_valid = true;
  result.T_world_curr = T_world_curr;
  result.total_ms = internal::MsSince(t_frame);
  has_prev = true;
  last_success = true;
  prev_frame.frame_sequence = frame_sequence;
  prev_frame.frame_index = result.frame_index;
  prev_frame.T_world_cam = T_world_curr;
  return result;
}

const internal::ImageShift& Pipeline::Impl::Shift() {
  if (!w.have_shift) {
    const internal::HeadFrontEnd& h0 = heads.front();
    w.shift = image_motion.Estimate(h0.prev.left(), h0.curr.left());
    w.have_shift = true;
  }
  return w.shift;
}

int Pipeline::Impl::AttemptAll(const internal::MotionHypothesis& hyp,
                               std::vector<internal::TrackAttempt>* attempts) {
  // The hypothesis is a motion of the reference head; each head tracks under
  // it mapped into its own frame with the adjoint of T_ref_head.
  attempts->resize(heads.size());
  int inliers = 0;
  for (std::size_t k = 0; k < heads.size(); ++k) {
    internal::HeadFrontEnd& h = heads[k];
    TrackingInput in;
    in.prev = &h.prev;
    in.curr = &h.curr;
    in.camera = &h.camera;
    in.prediction_source = hyp.source;
    in.prior_rotation = hyp.prior_rotation;
    const Eigen::Isometry3d T_head_ref = h.T_ref_head.inverse();
    in.T_prev_curr_predicted = T_head_ref * hyp.T_prev_curr * h.T_ref_head;
    const Matrix6d A = Adjoint(T_head_ref);
    in.prediction_covariance = A * hyp.covariance * A.transpose();
    internal::TrackAttempt& a = (*attempts)[k];
    h.Attempt(in, options, &a);
    if (!a.status.ok()) return -1;
    inliers += a.c.NumInliers();
  }
  return inliers;
}

Status Pipeline::Impl::Acquire(const MotionPrior& prior, MotionResult* result) {
  // Issue 12: the primary hypothesis first; when its tracking is weak (or
  // there is none), the alternates; the most pre-fit inliers win.
  for (internal::HeadFrontEnd& h : heads) {
    VO_RETURN_IF_ERROR(Tagged(h.PrepareCurrent(&result->stages), h.tag));
  }
  auto try_one = [&](const internal::MotionHypothesis& hyp) -> Status {
    w.hypotheses.push_back(hyp);
    const int n = AttemptAll(hyp, &w.trial);
    for (auto& a : w.trial) Append(&result->stages, &a.summaries);
    for (std::size_t k = 0; n < 0 && k < w.trial.size(); ++k) {
      VO_RETURN_IF_ERROR(Tagged(w.trial[k].status, heads[k].tag));
    }
    if (n > w.best_inliers) {
      w.best_inliers = n;
      std::swap(w.best, w.trial);
      result->prediction = hyp.source;
      w.tracked_motion = hyp.T_prev_curr;
    }
    return OkStatus();
  };
  internal::MotionHypothesis primary;
  if (predictor.Primary(prior, &primary)) VO_RETURN_IF_ERROR(try_one(primary));
  if (w.best_inliers < 0 || !predictor.Accept(w.best_inliers)) {
    const std::vector<internal::MotionHypothesis> alternates =
        predictor.Alternates(Shift(), heads.front().camera, w.hypotheses);
    for (const internal::MotionHypothesis& alt : alternates) VO_RETURN_IF_ERROR(try_one(alt));
  }
  result->hypotheses_tried = static_cast<int>(w.hypotheses.size());
  result->prediction_inliers = std::max(0, w.best_inliers);
  result->blur_floor_px = heads.front().blur_floor_px().maxCoeff();
  return OkStatus();
}

void Pipeline::Impl::Fuse(const std::vector<internal::TrackAttempt>& attempts) {
  // One fit over all heads' points in the reference head's frame
  // (MotionEstimationFusion, Doc 6.5 p.29).
  w.P.clear();
  w.Q.clear();
  w.inlier.clear();
  w.head_offset.clear();
  for (std::size_t k = 0; k < heads.size() && k < attempts.size(); ++k) {
    const internal::HeadFrontEnd& h = heads[k];
    const internal::Correspondences& c = attempts[k].c;
    w.head_offset.push_back(w.P.size());
    const Eigen::Matrix3d R = h.T_ref_head.linear();
    for (std::size_t i = 0; i < c.P.size(); ++i) {
      StereoFeature p = c.P[i], q = c.Q[i];
      if (k > 0) {
        p.p_cam = h.T_ref_head * p.p_cam;
        q.p_cam = h.T_ref_head * q.p_cam;
        p.covariance = R * p.covariance * R.transpose();
        q.covariance = R * q.covariance * R.transpose();
      }
      w.P.push_back(p);
      w.Q.push_back(q);
      w.inlier.push_back(c.inlier[i]);
    }
  }
}

Status Pipeline::Impl::Fit(const MotionPrior& prior, std::vector<StageSummary>* summaries) {
  const int n = CountInliers(w.inlier);
  if (n < options.min_inliers) {
    return FailedPreconditionError("too few temporal matches (" + std::to_string(n) +
                                   " < min_inliers " + std::to_string(options.min_inliers) + ")");
  }
  internal::FitProblem fp;
  fp.P = &w.P;
  fp.Q = &w.Q;
  fp.inlier = &w.inlier;
  fp.camera = &heads.front().camera;
  fp.prior = &prior;
  fp.frame_sequence = frame_sequence;
  fp.solves = &solves_this_frame;
  if (options.stationary_points == "before_fit") w.inlier_before_fit = w.inlier;
  // The reference head's kAfterFit rejectors see every head's points.
  internal::FitLoopOptions loop;
  loop.max_refits = options.max_refits;
  loop.refit_guard = options.refit_guard;
  loop.rejudge = options.refit_rejudge;
  VO_RETURN_IF_ERROR(internal::FitWithRefits(solvers, heads.front().rejectors, loop, fp,
                                             &w.estimate, summaries));
  const int after = CountInliers(w.inlier);
  if (after < options.min_inliers) {
    return FailedPreconditionError("too few inliers (" + std::to_string(after) +
                                   " < min_inliers " + std::to_string(options.min_inliers) + ")");
  }
  return OkStatus();
}

double Pipeline::Impl::PredictionGapPx() const {
  // Median distance (reference-head left pixels) between where the tracked
  // hypothesis and where the fitted motion put the previous frame's
  // features: all of them, since a wrong hypothesis tracks only the points
  // it happens to predict well (the far ones under a wrong translation).
  if (w.hypotheses.empty()) return 0.0;
  const Eigen::Isometry3d A = w.tracked_motion.inverse(), B = w.estimate.T_prev_curr.inverse();
  const internal::HeadFrontEnd& h0 = heads.front();
  std::vector<double> gaps;
  for (const StereoFeature& p : h0.prev.stereo) {
    const Eigen::Vector3d a = A * p.p_cam, b = B * p.p_cam;
    if (!(a.z() > 0.1 && b.z() > 0.1)) continue;
    gaps.push_back((h0.camera.ProjectLeft(a) - h0.camera.ProjectLeft(b)).norm());
  }
  if (gaps.empty()) return 0.0;
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<long>(gaps.size() / 2), gaps.end());
  return gaps[gaps.size() / 2];
}

bool Pipeline::Impl::Retrack(const MotionPrior& prior, MotionResult* result) {
  // After an acquisition the fitted motion is a better prediction than any
  // hypothesis (a wrong hypothesis finds the far points, which barely move,
  // and mismatches the near ones): track again around it and keep the
  // result when it has at least as many inliers after the fit.
  internal::MotionHypothesis h;
  h.source = result->prediction;
  h.T_prev_curr = w.estimate.T_prev_curr;
  const double st = 0.05 + 0.1 * w.estimate.T_prev_curr.translation().norm();
  h.covariance.setZero();
  h.covariance.diagonal() << 1e-4, 1e-4, 1e-4, st * st, st * st, st * st;
  const int n = AttemptAll(h, &w.trial);
  std::vector<StageSummary> summaries;
  for (auto& a : w.trial) Append(&summaries, &a.summaries);
  if (n < 0) return false;
  // The current fit is set aside (moved, not copied) and restored when the
  // retrack does not win.
  std::vector<StereoFeature> P0, Q0;
  std::vector<std::uint8_t> inlier0, before0;
  std::vector<std::size_t> offset0;
  std::swap(P0, w.P);
  std::swap(Q0, w.Q);
  std::swap(inlier0, w.inlier);
  std::swap(before0, w.inlier_before_fit);
  std::swap(offset0, w.head_offset);
  const MotionEstimate estimate0 = w.estimate;
  Fuse(w.trial);
  if (Fit(prior, &summaries).ok() &&
      CountInliers(w.inlier) >= CountInliers(inlier0)) {
    std::swap(w.best, w.trial);
    ++result->hypotheses_tried;
    w.tracked_motion = h.T_prev_curr;
    for (auto& s : summaries) result->stages.push_back(std::move(s));
    return true;
  }
  std::swap(P0, w.P);
  std::swap(Q0, w.Q);
  std::swap(inlier0, w.inlier);
  std::swap(before0, w.inlier_before_fit);
  std::swap(offset0, w.head_offset);
  w.estimate = estimate0;
  return false;
}

Status Pipeline::Impl::CommitAll(MotionResult* result) {
  for (std::size_t k = 0; k < heads.size(); ++k) {
    if (k >= w.best.size() || !w.best[k].status.ok()) continue;
    VO_RETURN_IF_ERROR(Tagged(heads[k].Commit(&w.best[k], &result->stages), heads[k].tag));
    result->num_features += static_cast<int>(heads[k].curr.stereo.size());
    result->num_matches += static_cast<int>(heads[k].correspondences().matches.size());
  }
  return OkStatus();
}

Status Pipeline::Impl::CheckPlausible(const MotionPrior& prior, int inliers) {
  // Issue 12, "no confident wrong answer": a motion far from every motion the
  // platform can plausibly have made (beyond hypothesis_gate in squared
  // Mahalanobis distance from the prior or constant velocity and from the
  // image-motion rotation; MotionPredictor::Plausible) that few inliers
  // support is more likely a consistent set of mismatches than the truth. A
  // well-supported surprise is accepted.
  if (!options.acquisition || inliers >= options.weak_support_inliers) return OkStatus();
  const std::vector<internal::MotionHypothesis> all =
      predictor.Plausible(prior, Shift(), heads.front().camera);
  const double d2 = internal::MinHypothesisDistance2(all, w.estimate.T_prev_curr,
                                                     w.estimate.covariance,
                                                     w.estimate.covariance_valid);
  if (!(d2 > options.hypothesis_gate)) return OkStatus();
  char buf[200];
  std::snprintf(buf, sizeof(buf),
                "implausible motion: squared distance %.1f > hypothesis_gate %.1f from every "
                "hypothesis with only %d inliers (< weak_support_inliers %d)",
                d2, options.hypothesis_gate, inliers, options.weak_support_inliers);
  return FailedPreconditionError(buf);
}

void Pipeline::Impl::DecideStationary(MotionResult* result) {
  if (!(options.stationary_gate > 0.0)) return;
  // The reference head only: its observations are in its own images.
  const std::size_t count = w.head_offset.size() > 1 ? w.head_offset[1] : w.P.size();
  const internal::StationaryVerdict v =
      internal::TestStationary(w.P, w.Q,
                               options.stationary_points == "fit" ? w.inlier : w.inlier_before_fit,
                               count, heads.front().camera,
                               w.estimate.T_prev_curr, options.stationary_gate);
  if (!v.stationary) return;
  // The reported motion (the best rotation, no translation) is off from the
  // fit by the translation it drops: that joins the fit's covariance
  // (Sigma + d d^T), so a slow motion the test could not resolve is covered.
  Eigen::Isometry3d T0 = Eigen::Isometry3d::Identity();
  T0.linear() = v.R_prev_curr;
  const Vector6d d = RightPerturbationError(T0, w.estimate.T_prev_curr);
  w.estimate.covariance += d * d.transpose();
  w.estimate.T_prev_curr = T0;
  result->stationary = true;
}

void Pipeline::Impl::RefineModels() {
  for (std::size_t k = 0; k < heads.size(); ++k) {
    internal::HeadFrontEnd& h = heads[k];
    MotionEstimate motion_h = w.estimate;
    const Eigen::Isometry3d T_head_ref = h.T_ref_head.inverse();
    motion_h.T_prev_curr = T_head_ref * w.estimate.T_prev_curr * h.T_ref_head;
    const Matrix6d A = Adjoint(T_head_ref);
    motion_h.covariance = A * w.estimate.covariance * A.transpose();
    const auto first = w.inlier.begin() + static_cast<long>(w.head_offset[k]);
    const std::vector<std::uint8_t> head_inlier(
        first, first + static_cast<long>(h.correspondences().matches.size()));
    h.RefineModel(head_inlier, motion_h);
  }
}

void Pipeline::Impl::Integrate(MotionResult* result, internal::Clock::time_point t_frame) {
  T_world_curr = T_world_curr * result->T_prev_curr;
  // Keep the rotation exactly orthonormal over long runs.
  T_world_curr.linear() = NearestRotation(T_world_curr.linear());
  result->T_world_curr = T_world_curr;
  world_covariance.Append(result->T_prev_curr, result->covariance);
  result->world_covariance = world_covariance.covariance();
  RunBackEnd(result);
  result->total_ms = internal::MsSince(t_frame);
  for (internal::HeadFrontEnd& h : heads) h.EndFrame();
}

void Pipeline::Impl::RunBackEnd(MotionResult* result) {
  // Step 9: a successful frame joins the window and the window is refined; a
  // failed one breaks the chain of motions, so the window restarts after it.
  if (tracks.capacity() > 0 && result->success) {
    WindowFrame curr;
    curr.frame_sequence = frame_sequence;
    curr.frame_index = result->frame_index;
    curr.T_world_cam = T_world_curr;
    RecordTracks(curr);
    RefineWindow(result);
  } else {
    tracks.Clear();
  }
  prev_frame.frame_sequence = frame_sequence;
  prev_frame.frame_index = result->frame_index;
  prev_frame.T_world_cam = T_world_curr;
}

void Pipeline::Impl::RecordTracks(const WindowFrame& curr) {
  // The reference head's committed correspondences with the final inliers
  // (one head only: Build() refuses a refiner with extra heads).
  const internal::Correspondences& c = heads.front().correspondences();
  const std::vector<std::uint8_t> inlier(
      w.inlier.begin(), w.inlier.begin() + static_cast<long>(std::min(c.P.size(), w.inlier.size())));
  tracks.AddLinkedFrame(prev_frame, curr, c.P, c.Q, inlier);
}

void Pipeline::Impl::RefineWindow(MotionResult* result) {
  RefinerInput in;
  in.frames = &tracks.frames();
  in.camera = &heads.front().camera;
  RefinerOutput out;
  // A refiner error is recorded in the summary; the frame keeps its odometry.
  const Status st = internal::CallStage(
      *refiner, Refiner::kStageKind, "", static_cast<int>(tracks.num_observations()),
      &result->stages, [&] { return refiner->Refine(in, &out); },
      [&] { return out.refined ? out.observations : 0; });
  if (!st.ok() || !out.refined) return;
  tracks.SetPoses(out.T_world_cam);
  const std::vector<WindowFrame>& frames = tracks.frames();
  for (std::size_t k = 1; k < frames.size(); ++k) {
    result->refined.push_back({frames[k].frame_index, frames[k].T_world_cam});
  }
  T_world_curr = frames.back().T_world_cam;
  result->T_world_curr = T_world_curr;
  result->refined_covariance = out.covariance;
  result->refined_covariance_valid = out.covariance_valid;
  result->refined_reference = {frames.front().frame_index, frames.front().T_world_cam};
}

Status Pipeline::Impl::ValidateFrames(const std::vector<StereoFrame>& frames) const {
  if (frames.size() != heads.size()) {
    return InvalidArgumentError("the pipeline has " + std::to_string(heads.size()) +
                                " stereo heads but " + std::to_string(frames.size()) +
                                " frames were given");
  }
  for (std::size_t k = 0; k < heads.size(); ++k) {
    const std::string what = "frame " + std::to_string(frames[k].index) +
                             (k == 0 ? std::string() : " head " + std::to_string(k));
    VO_RETURN_IF_ERROR(heads[k].camera.ValidateImages(frames[k].left, frames[k].right)
                           .WithContext(what));
  }
  return OkStatus();
}

MotionResult Pipeline::Impl::Duplicate(const StereoFrame& frame,
                                       internal::Clock::time_point t_frame) const {
  // Every image repeats the previous, successful pair bit for bit (a
  // duplicated frame in the stream, or a noise-free camera at rest): the
  // motion is zero and the frame adds nothing. The state is left as it is,
  // so the next frame is measured from the last distinct one, over the
  // whole interval.
  MotionResult dup;
  dup.frame_index = frame.index;
  dup.success = true;
  dup.covariance_valid = false;
  dup.T_world_curr = T_world_curr;
  dup.world_covariance = world_covariance.covariance();
  dup.total_ms = internal::MsSince(t_frame);
  return dup;
}

void Pipeline::Impl::Succeed(MotionResult* result) {
  result->success = true;
  result->T_prev_curr = w.estimate.T_prev_curr;
  result->covariance = w.estimate.covariance;
  result->covariance_valid = w.estimate.covariance_valid;
  result->num_inliers = CountInliers(w.inlier);
  result->inlier_track_ids.clear();
  result->inlier_track_ids.reserve(static_cast<std::size_t>(result->num_inliers));
  // The current features take their previous feature's id when the head
  // commits (after the fit), so the id is read from P.
  for (std::size_t i = 0; i < w.inlier.size() && i < w.P.size(); ++i) {
    if (w.inlier[i]) result->inlier_track_ids.push_back(w.P[i].track_id);
  }
  predictor.OnSuccess(w.estimate.T_prev_curr, result->prediction_inliers);
  if (options.model_refinement) RefineModels();
}

std::string Pipeline::Impl::SwappedStereoHint() const {
  // Said on the failed frame itself: the cause is in the input, not in a stage.
  const FrameState& c = heads.front().curr;
  if (c.left_pyramid.empty() || c.right_pyramid.empty()) return "";
  const internal::StereoOrderVerdict v =
      internal::CheckStereoOrder(c.left_pyramid.front(), c.right_pyramid.front());
  if (!v.swapped) return "";
  return "; disparities are negative (" + std::to_string(v.strips_positive) + " of " +
         std::to_string(v.strips_measured) +
         " image strips): are the left and right images (image_0 and image_1) swapped?";
}

void Pipeline::Impl::Fail(const Status& failure, const MotionPrior& prior, bool frozen,
                          MotionResult* result) {
  // Losing track is data, not an error: report it, use the fallback motion.
  result->success = false;
  result->failure_reason = failure.message();
  if (!frozen) result->failure_reason += SwappedStereoHint();
  result->covariance_valid = false;
  result->num_inliers = 0;
  result->T_prev_curr = predictor.Fallback(prior, &result->fallback);
  result->covariance = predictor.FallbackCovariance(prior, result->fallback);
  predictor.OnFailure();
  if (frozen) {
    // No features on a frozen frame: nothing is carried to the next one.
    for (internal::HeadFrontEnd& h : heads) h.curr.ClearFeatures();
  } else if (options.acquisition) {
    // Recovery: the next frame tracks from a full, fresh feature set of this
    // frame, not from the tracks that just failed.
    for (internal::HeadFrontEnd& h : heads) {
      if (h.tracker->mode() == TrackerMode::kTrackIntoLeft) (void)h.Bootstrap(&result->stages);
    }
  }
}

StatusOr<MotionResult> Pipeline::Impl::Process(const std::vector<StereoFrame>& frames) {
  VO_RETURN_IF_ERROR(ValidateFrames(frames));
  const StereoFrame& frame = frames.front();
  const auto t_frame = internal::Clock::now();
  ++frame_sequence;
  solves_this_frame = 0;
  const Repeats repeats = CompareWithPrevious(frames);
  if (last_success && repeats.duplicate) return Duplicate(frame, t_frame);
  const std::string& frozen = repeats.frozen;
  predictor.BeginFrame(has_prev ? frame.timestamp - heads.front().prev.timestamp : 0.0);
  for (std::size_t k = 0; k < heads.size(); ++k) heads[k].BeginFrame(frames[k]);
  if (!has_prev) {
    return Bootstrap(frame.index, t_frame);
  }

  // predict + track (Acquire) -> fuse -> fit [-> retrack] -> commit -> check -> integrate.
  MotionResult result;
  result.frame_index = frame.index;
  w.Clear();
  Status failure = frozen.empty() ? OkStatus() : FailedPreconditionError(frozen);
  if (failure.ok()) failure = Acquire(frame.prior, &result);
  Fuse(w.best);
  if (failure.ok()) failure = Fit(frame.prior, &result.stages);
  for (int k = 0; failure.ok() && options.acquisition && k < options.max_retracks; ++k) {
    if (PredictionGapPx() <= options.retrack_gap_px || !Retrack(frame.prior, &result)) break;
  }
  if (frozen.empty()) {
    const Status st = CommitAll(&result);
    if (failure.ok()) failure = st;
  }
  if (failure.ok()) failure = CheckPlausible(frame.prior, CountInliers(w.inlier));
  if (failure.ok()) {
    DecideStationary(&result);
    Succeed(&result);
  } else {
    Fail(failure, frame.prior, !frozen.empty(), &result);
  }
  last_success = result.success;
  Integrate(&result, t_frame);
  return result;
}

// ---------------------------------------------------------------------------
// Pipeline

Pipeline::Pipeline(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Pipeline::Pipeline(Pipeline&&) noexcept = default;
Pipeline& Pipeline::operator=(Pipeline&&) noexcept = default;
Pipeline::~Pipeline() = default;

StatusOr<MotionResult> Pipeline::Process(const StereoFrame& frame) {
  if (impl_->heads.size() != 1) {
    return FailedPreconditionError("the pipeline has " + std::to_string(impl_->heads.size()) +
                                   " stereo heads: call ProcessHeads()");
  }
  return impl_->Process({frame});
}
StatusOr<MotionResult> Pipeline::ProcessHeads(const std::vector<StereoFrame>& frames) {
  return impl_->Process(frames);
}
int Pipeline::num_heads() const { return static_cast<int>(impl_->heads.size()); }
Eigen::Isometry3d Pipeline::T_world_curr() const { return impl_->T_world_curr; }
const StereoCamera& Pipeline::camera() const { return impl_->heads.front().camera; }
void Pipeline::Reset() { impl_->Reset(); }
const std::vector<StereoFeature>& Pipeline::CurrentFeatures() const {
  const internal::HeadFrontEnd& h = impl_->heads.front();
  return impl_->has_prev ? h.prev.stereo : h.curr.stereo;
}

std::string Pipeline::EffectiveConfigYaml() const {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "plugins" << "[";
  for (const std::string& p : impl_->plugins) fs << p;
  fs << "]";
  fs << "pipeline" << "{";
  WriteOptions(impl_->options, &fs);
  fs << "}";
  auto write_stage = [&fs](const char* key, const Stage& s) {
    if (key != nullptr) fs << key;
    fs << "{" << "name" << s.name() << "options" << "{";
    s.WriteOptions(&fs);
    fs << "}" << "}";
  };
  const internal::HeadFrontEnd& h0 = impl_->heads.front();
  write_stage("detector", *h0.detector);
  write_stage("stereo_matcher", *h0.matcher);
  write_stage("tracker", *h0.tracker);
  fs << "outlier_rejectors" << "[";
  for (const auto& r : h0.rejectors) write_stage(nullptr, *r);
  fs << "]";
  fs << "motion_solvers" << "[";
  for (const auto& s : impl_->solvers) write_stage(nullptr, *s);
  fs << "]";
  write_stage("refiner", *impl_->refiner);
  return fs.releaseAndGetString();
}

// ---------------------------------------------------------------------------
// PipelineBuilder

struct PipelineBuilder::State {
  StereoCamera camera;
  bool has_camera = false;
  PipelineOptions options;
  std::unique_ptr<Detector> detector;
  std::unique_ptr<StereoMatcher> matcher;
  std::unique_ptr<Tracker> tracker;
  std::vector<std::unique_ptr<OutlierRejector>> rejectors;
  std::vector<std::unique_ptr<MotionSolver>> solvers;
  std::unique_ptr<Refiner> refiner;
  std::vector<std::string> plugins;
  // Extra stereo heads (fusion) and the config nodes their stages are made from.
  std::vector<std::pair<StereoCamera, Eigen::Isometry3d>> extra_heads;
  bool from_config = false;
  ConfigNode detector_node, matcher_node, tracker_node, rejectors_node;
};

PipelineBuilder::PipelineBuilder() : state_(std::make_unique<State>()) {}
PipelineBuilder::~PipelineBuilder() = default;
PipelineBuilder::PipelineBuilder(PipelineBuilder&&) noexcept = default;
PipelineBuilder& PipelineBuilder::operator=(PipelineBuilder&&) noexcept = default;

PipelineBuilder& PipelineBuilder::SetCamera(const StereoCamera& camera) {
  state_->camera = camera;
  state_->has_camera = true;
  return *this;
}
PipelineBuilder& PipelineBuilder::AddHead(const StereoCamera& camera,
                                          const Eigen::Isometry3d& T_ref_head) {
  state_->extra_heads.emplace_back(camera, T_ref_head);
  return *this;
}
PipelineBuilder& PipelineBuilder::SetOptions(const PipelineOptions& options) {
  state_->options = options;
  return *this;
}
PipelineBuilder& PipelineBuilder::SetThreads(int threads) {
  state_->options.threads = threads;
  return *this;
}
PipelineBuilder& PipelineBuilder::SetDetector(std::unique_ptr<Detector> d) {
  state_->detector = std::move(d);
  return *this;
}
PipelineBuilder& PipelineBuilder::SetStereoMatcher(std::unique_ptr<StereoMatcher> m) {
  state_->matcher = std::move(m);
  return *this;
}
PipelineBuilder& PipelineBuilder::SetTracker(std::unique_ptr<Tracker> t) {
  state_->tracker = std::move(t);
  return *this;
}
PipelineBuilder& PipelineBuilder::AddOutlierRejector(std::unique_ptr<OutlierRejector> r) {
  state_->rejectors.push_back(std::move(r));
  return *this;
}
PipelineBuilder& PipelineBuilder::AddMotionSolver(std::unique_ptr<MotionSolver> s) {
  state_->solvers.push_back(std::move(s));
  return *this;
}
PipelineBuilder& PipelineBuilder::SetRefiner(std::unique_ptr<Refiner> r) {
  state_->refiner = std::move(r);
  return *this;
}

Status PipelineBuilder::FromConfig(const ConfigNode& root) {
  if (!root.IsMap()) return InvalidArgumentError(root.Where() + ": expected a map at the top level");
  static const char* kKeys[] = {"plugins", "pipeline", "camera", "detector", "stereo_matcher",
                                "tracker", "outlier_rejectors", "motion_solvers", "refiner"};
  for (const std::string& key : root.Keys()) {
    bool known = false;
    for (const char* k : kKeys) known = known || key == k;
    if (!known) {
      return InvalidArgumentError(root.Where(key) + ": unknown key '" + key +
                                  "' (known keys: plugins, pipeline, camera, detector, "
                                  "stereo_matcher, tracker, outlier_rejectors, motion_solvers, refiner)");
    }
  }
  // Plugins first: they may provide the stages named below. Relative paths
  // are resolved against the config file's folder.
  std::vector<std::string> plugins;
  VO_RETURN_IF_ERROR(root.Get("plugins", &plugins));
  for (std::string p : plugins) {
    if (!p.empty() && p[0] != '/') {
      const std::string& file = root.file();
      const auto slash = file.find_last_of('/');
      if (slash != std::string::npos) p = file.substr(0, slash + 1) + p;
    }
    VO_RETURN_IF_ERROR(LoadPlugin(p).WithContext(root.Where("plugins")));
    state_->plugins.push_back(p);
  }
  VO_RETURN_IF_ERROR(ReadOptions(root["pipeline"], &state_->options));
  if (root.Has("camera")) {
    CameraOptions cam;
    VO_RETURN_IF_ERROR(ReadOptions(root["camera"], &cam));
    SetCamera(cam.c);
  }
  state_->from_config = true;
  state_->detector_node = root["detector"];
  state_->matcher_node = root["stereo_matcher"];
  state_->tracker_node = root["tracker"];
  state_->rejectors_node = root["outlier_rejectors"];
  if (root.Has("detector")) VO_RETURN_IF_ERROR(CreateStage(root["detector"], &state_->detector));
  if (root.Has("stereo_matcher")) {
    VO_RETURN_IF_ERROR(CreateStage(root["stereo_matcher"], &state_->matcher));
  }
  if (root.Has("tracker")) VO_RETURN_IF_ERROR(CreateStage(root["tracker"], &state_->tracker));
  if (root.Has("refiner")) VO_RETURN_IF_ERROR(CreateStage(root["refiner"], &state_->refiner));
  auto read_list = [&root](const char* key, auto* list) -> Status {
    if (!root.Has(key)) return OkStatus();
    ConfigNode seq = root[key];
    if (!seq.IsSeq()) return InvalidArgumentError(seq.Where() + ": expected a sequence of stages");
    list->clear();
    for (int i = 0; i < seq.size(); ++i) {
      typename std::remove_reference_t<decltype(*list)>::value_type stage;
      VO_RETURN_IF_ERROR(CreateStage(seq.at(i), &stage));
      list->push_back(std::move(stage));
    }
    return OkStatus();
  };
  VO_RETURN_IF_ERROR(read_list("outlier_rejectors", &state_->rejectors));
  VO_RETURN_IF_ERROR(read_list("motion_solvers", &state_->solvers));
  return OkStatus();
}

StatusOr<Pipeline> PipelineBuilder::Build() {
  State& s = *state_;
  if (!s.has_camera) return FailedPreconditionError("PipelineBuilder: no camera set");
  VO_RETURN_IF_ERROR(s.camera.Validate());
  VO_RETURN_IF_ERROR(s.options.Validate().WithContext("pipeline"));
  if (!s.detector) return FailedPreconditionError("PipelineBuilder: no detector");
  if (!s.matcher) return FailedPreconditionError("PipelineBuilder: no stereo_matcher");
  if (!s.tracker) return FailedPreconditionError("PipelineBuilder: no tracker");
  if (s.solvers.empty()) return FailedPreconditionError("PipelineBuilder: no motion_solvers");
  for (const auto& r : s.rejectors) {
    if (!r) return FailedPreconditionError("PipelineBuilder: null outlier_rejector");
  }
  for (const auto& m : s.solvers) {
    if (!m) return FailedPreconditionError("PipelineBuilder: null motion_solver");
  }
  const bool describes = s.detector->ProducesDescriptors();
  if (s.matcher->NeedsDescriptors() && !describes) {
    return FailedPreconditionError("stereo_matcher '" + s.matcher->name() +
                                   "' needs descriptors but detector '" + s.detector->name() +
                                   "' produces none");
  }
  if (s.matcher->NeedsDescriptors() && s.tracker->mode() == TrackerMode::kTrackIntoLeft) {
    return FailedPreconditionError("stereo_matcher '" + s.matcher->name() +
                                   "' needs descriptors, but tracker '" + s.tracker->name() +
                                   "' tracks positions into the left image, which carry none");
  }
  if (s.tracker->NeedsDescriptors() && !describes) {
    return FailedPreconditionError("tracker '" + s.tracker->name() +
                                   "' needs descriptors but detector '" + s.detector->name() +
                                   "' produces none");
  }
  if (!s.refiner) {
    StatusOr<std::unique_ptr<Refiner>> none = MakeNoRefiner();
    VO_RETURN_IF_ERROR(none.status());
    s.refiner = std::move(none).value();
  }
  if (s.refiner->window_frames() > 0 && !s.extra_heads.empty()) {
    return FailedPreconditionError("refiner '" + s.refiner->name() +
                                   "' refines one stereo head; this pipeline has " +
                                   std::to_string(1 + s.extra_heads.size()));
  }
  auto impl = std::make_unique<Pipeline::Impl>();
  impl->options = s.options;
  impl->world_covariance =
      WorldCovarianceChain(s.options.world_scale_sigma, s.options.world_rotation_sigma);
  impl->solvers = std::move(s.solvers);
  impl->refiner = std::move(s.refiner);
  impl->tracks.Configure(impl->refiner->window_frames());
  impl->plugins = s.plugins;
  impl->predictor.Configure(s.options);
  internal::HeadFrontEnd h0;
  h0.camera = s.camera;
  h0.detector = std::move(s.detector);
  h0.matcher = std::move(s.matcher);
  h0.tracker = std::move(s.tracker);
  h0.rejectors = std::move(s.rejectors);
  h0.FinishSetup();
  impl->heads.push_back(std::move(h0));
  if (!s.extra_heads.empty()) {
    if (!s.from_config) {
      return FailedPreconditionError(
          "PipelineBuilder: extra stereo heads need FromConfig() (their stages are created "
          "from the same config as the reference head's)");
    }
    // Fusion fits 3-D points of all heads in the reference frame; residuals
    // that reproject into one camera would be wrong for the other heads.
    for (const auto& solver : impl->solvers) {
      if (solver->residual_space() != ResidualSpace::kPoints3d) {
        return FailedPreconditionError("motion_solver '" + solver->name() +
                                       "' uses reprojection residuals, which a multi-head "
                                       "(fusion) pipeline does not support; use residual: \"3d\"");
      }
    }
    for (std::size_t k = 0; k < s.extra_heads.size(); ++k) {
      internal::HeadFrontEnd h;
      h.camera = s.extra_heads[k].first;
      h.T_ref_head = s.extra_heads[k].second;
      h.tag = "[" + std::to_string(k + 1) + "]";
      const std::string which = "head " + std::to_string(k + 1);
      VO_RETURN_IF_ERROR(h.camera.Validate().WithContext(which));
      if (!h.T_ref_head.matrix().allFinite()) {
        return InvalidArgumentError(which + ": T_ref_head is not finite");
      }
      VO_RETURN_IF_ERROR(CreateStage(s.detector_node, &h.detector));
      VO_RETURN_IF_ERROR(CreateStage(s.matcher_node, &h.matcher));
      VO_RETURN_IF_ERROR(CreateStage(s.tracker_node, &h.tracker));
      for (int i = 0; i < s.rejectors_node.size(); ++i) {
        std::unique_ptr<OutlierRejector> r;
        VO_RETURN_IF_ERROR(CreateStage(s.rejectors_node.at(i), &r));
        h.rejectors.push_back(std::move(r));
      }
      h.FinishSetup();
      impl->heads.push_back(std::move(h));
    }
  }
  for (internal::HeadFrontEnd& h : impl->heads) h.blur_floor = s.options.blur_floor;
  impl->ShareTaskRunner(MakeTaskRunner(s.options.threads));
  state_ = std::make_unique<State>();
  return Pipeline(std::move(impl));
}

}  // namespace vo
