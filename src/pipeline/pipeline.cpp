// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>
#include <utility>

#include "vo/geometry/so3.h"
#include "vo/plugin.h"
#include "vo/registry.h"

namespace vo {

Status PipelineOptions::Validate() const {
  VO_VALIDATE(min_inliers >= 3, "min_inliers", min_inliers);
  VO_VALIDATE(max_refits >= 0 && max_refits <= 20, "max_refits", max_refits);
  VO_VALIDATE(fallback == "constant_velocity" || fallback == "identity" || fallback == "prior",
              "fallback", fallback);
  VO_VALIDATE(prediction == "constant_velocity" || prediction == "identity", "prediction",
              prediction);
  VO_VALIDATE(max_track_age >= 0, "max_track_age", max_track_age);
  return OkStatus();
}

namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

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

namespace {

/// Adjoint of X = (R, t) for the [rotation; translation] ordering:
/// X Exp(xi) X^-1 = Exp(Ad_X xi).
Matrix6d Adjoint(const Eigen::Isometry3d& X) {
  Matrix6d A = Matrix6d::Zero();
  A.topLeftCorner<3, 3>() = X.linear();
  A.bottomRightCorner<3, 3>() = X.linear();
  A.bottomLeftCorner<3, 3>() = Skew(X.translation()) * X.linear();
  return A;
}

}  // namespace

/// One stereo head: its camera, its pose in the reference head's camera frame,
/// its own front-end stages and frame states. PipelineHead 0 is the reference.
struct PipelineHead {
  StereoCamera camera;
  Eigen::Isometry3d T_ref_head = Eigen::Isometry3d::Identity();
  std::unique_ptr<Detector> detector;
  std::unique_ptr<StereoMatcher> matcher;
  std::unique_ptr<Tracker> tracker;
  std::vector<std::unique_ptr<OutlierRejector>> rejectors;
  int pyramid_levels = 1;
  FrameState prev;
  FrameState curr;
  // Per-frame correspondences (in this head's camera frame).
  std::vector<TemporalMatch> matches;
  std::vector<StereoFeature> P, Q;
  std::vector<std::uint8_t> inlier;
  /// Covariance of each tracked position (kTrackIntoLeft), indexed like
  /// curr.stereo; NaN for features not tracked this frame.
  std::vector<Eigen::Matrix2d> track_covariance;
  std::string tag;  ///< "" for head 0, "[k]" for head k (stage summaries)
};

struct Pipeline::Impl {
  PipelineOptions options;
  std::vector<PipelineHead> heads;
  std::vector<std::unique_ptr<MotionSolver>> solvers;
  std::vector<std::string> plugins;

  bool has_prev = false;
  Eigen::Isometry3d T_world_curr = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d last_motion = Eigen::Isometry3d::Identity();
  bool has_last_motion = false;
  std::int64_t next_track_id = 0;

  StatusOr<MotionResult> Process(const std::vector<StereoFrame>& frames);
  void DetectAndMatch(PipelineHead& h, const std::vector<Feature2D>& retained, MotionResult* result);
  void FrontEnd(PipelineHead& h, const TrackingInput& tin, MotionResult* result, std::string* failure);
  void SolveChain(const std::vector<StereoFeature>& P, const std::vector<StereoFeature>& Q,
                  const std::vector<std::uint8_t>& inlier, const MotionPrior& prior,
                  MotionEstimate* final_estimate, std::string* failure, MotionResult* result);
  void RefineModel(PipelineHead& h, const std::vector<std::uint8_t>& inlier,
                   const MotionEstimate& motion);
  void Reset() {
    for (PipelineHead& h : heads) {
      h.prev = FrameState();
      h.curr = FrameState();
      h.detector->Reset();
      h.matcher->Reset();
      h.tracker->Reset();
      for (auto& r : h.rejectors) r->Reset();
    }
    has_prev = false;
    T_world_curr.setIdentity();
    last_motion.setIdentity();
    has_last_motion = false;
    next_track_id = 0;
    for (auto& s : solvers) s->Reset();
  }
};

namespace {

void AddSummary(MotionResult* result, const Stage& stage, const char* kind, const std::string& tag,
                double ms, int in, int out, const Status& status) {
  StageSummary s;
  s.stage = std::string(kind) + tag;
  s.name = stage.name();
  s.ms = ms;
  s.input_count = in;
  s.output_count = out;
  if (!status.ok()) s.message = status.message();
  result->stages.push_back(std::move(s));
}

int CountInliers(const std::vector<std::uint8_t>& inlier) {
  return static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
}

}  // namespace

void Pipeline::Impl::DetectAndMatch(PipelineHead& h, const std::vector<Feature2D>& retained,
                                    MotionResult* result) {
  // Step 1-2: detect new features in the left image, skipping retained ones
  // (Doc 6.5 p.9), then stereo-match them (Doc 6.5 p.10-18 / Johansson 3.6).
  FrameState& curr = h.curr;
  FeatureSet fresh;
  auto t0 = Clock::now();
  Status st = h.detector->Detect(curr.left_pyramid, ImageSide::kLeft, retained, &fresh);
  if (h.matcher->NeedsRightFeatures() && st.ok()) {
    st = h.detector->Detect(curr.right_pyramid, ImageSide::kRight, {}, &curr.right_features);
  }
  AddSummary(result, *h.detector, Detector::kStageKind, h.tag, MsSince(t0),
             static_cast<int>(retained.size()),
             static_cast<int>(fresh.size() + curr.right_features.size()), st);
  if (!st.ok()) return;
  for (Feature2D& f : fresh.features) {
    f.track_id = next_track_id++;
    f.age = 0;
  }
  std::vector<StereoFeature> matched;
  t0 = Clock::now();
  st = h.matcher->Match(curr, h.camera, fresh, &matched);
  AddSummary(result, *h.matcher, StereoMatcher::kStageKind, h.tag, MsSince(t0),
             static_cast<int>(fresh.size()), static_cast<int>(matched.size()), st);
  if (!st.ok()) return;
  const int offset = static_cast<int>(curr.left_features.size());
  const bool keep_descriptors = curr.left_features.features.empty() && !fresh.descriptors.empty();
  for (StereoFeature& s : matched) {
    if (s.left_index < 0 || s.left_index >= static_cast<int>(fresh.size())) continue;
    const Feature2D& f = fresh.features[static_cast<std::size_t>(s.left_index)];
    s.track_id = f.track_id;
    s.left.track_id = f.track_id;
    s.left.age = 0;
    s.left_index += offset;
    curr.stereo.push_back(s);
  }
  for (const Feature2D& f : fresh.features) curr.left_features.features.push_back(f);
  if (keep_descriptors) {
    curr.left_features.descriptors = fresh.descriptors;
  } else {
    // Tracked features carry no descriptors: rows could not stay aligned.
    curr.left_features.descriptors.release();
  }
}

void Pipeline::Impl::FrontEnd(PipelineHead& h, const TrackingInput& tin, MotionResult* result,
                              std::string* failure) {
  FrameState& prev = h.prev;
  FrameState& curr = h.curr;
  h.matches.clear();
  h.track_covariance.clear();
  TrackingOutput tout;
  if (h.tracker->mode() == TrackerMode::kTrackIntoLeft) {
    // Step 3 of Doc 6.5: track into the new left image, re-match stereo.
    auto t0 = Clock::now();
    Status st = h.tracker->Track(tin, &tout);
    AddSummary(result, *h.tracker, Tracker::kStageKind, h.tag, MsSince(t0),
               static_cast<int>(prev.stereo.size()), static_cast<int>(tout.matches.size()), st);
    if (!st.ok()) *failure = "tracker " + h.tracker->name() + ": " + st.message();
    FeatureSet tracked;
    for (std::size_t i = 0; st.ok() && i < tout.matches.size(); ++i) {
      const StereoFeature& p = prev.stereo[static_cast<std::size_t>(tout.matches[i].prev)];
      Feature2D f = tout.curr_left[i];
      f.track_id = p.track_id;
      f.age = p.left.age + 1;
      tracked.features.push_back(f);
    }
    std::vector<StereoFeature> stereo;
    if (st.ok()) {
      t0 = Clock::now();
      st = h.matcher->Match(curr, h.camera, tracked, &stereo);
      AddSummary(result, *h.matcher, StereoMatcher::kStageKind, h.tag, MsSince(t0),
                 static_cast<int>(tracked.size()), static_cast<int>(stereo.size()), st);
      if (!st.ok()) *failure = "stereo_matcher " + h.matcher->name() + ": " + st.message();
    }
    for (StereoFeature& s : stereo) {
      if (s.left_index < 0 || s.left_index >= static_cast<int>(tracked.size())) continue;
      const Feature2D& f = tracked.features[static_cast<std::size_t>(s.left_index)];
      if (options.max_track_age > 0 && f.age > options.max_track_age) continue;
      s.track_id = f.track_id;
      s.left.track_id = f.track_id;
      s.left.age = f.age;
      h.matches.push_back({tout.matches[static_cast<std::size_t>(s.left_index)].prev,
                           static_cast<int>(curr.stereo.size())});
      curr.stereo.push_back(s);
      if (options.add_tracking_covariance) {
        // Indexed like curr.stereo; NaN = not a tracked feature.
        h.track_covariance.resize(curr.stereo.size(),
                                  Eigen::Matrix2d::Constant(std::numeric_limits<double>::quiet_NaN()));
        h.track_covariance.back() = f.covariance;
      }
    }
    curr.left_features = tracked;
  }

  std::vector<Feature2D> retained;
  for (const StereoFeature& s : curr.stereo) retained.push_back(s.left);
  DetectAndMatch(h, retained, result);

  if (h.tracker->mode() == TrackerMode::kMatchStereoFeatures) {
    auto t0 = Clock::now();
    Status st = h.tracker->Track(tin, &tout);
    AddSummary(result, *h.tracker, Tracker::kStageKind, h.tag, MsSince(t0),
               static_cast<int>(prev.stereo.size()), static_cast<int>(tout.matches.size()), st);
    if (!st.ok()) *failure = "tracker " + h.tracker->name() + ": " + st.message();
    for (const TemporalMatch& m : tout.matches) {
      if (m.curr < 0 || m.curr >= static_cast<int>(curr.stereo.size())) continue;
      const StereoFeature& p = prev.stereo[static_cast<std::size_t>(m.prev)];
      StereoFeature& q = curr.stereo[static_cast<std::size_t>(m.curr)];
      const int age = p.left.age + 1;
      if (options.max_track_age > 0 && age > options.max_track_age) continue;
      q.track_id = p.track_id;
      q.left.track_id = p.track_id;
      q.left.age = age;
      h.matches.push_back(m);
    }
  }

  h.P.clear();
  h.Q.clear();
  for (const TemporalMatch& m : h.matches) {
    h.P.push_back(prev.stereo[static_cast<std::size_t>(m.prev)]);
    h.Q.push_back(curr.stereo[static_cast<std::size_t>(m.curr)]);
  }
  if (options.add_tracking_covariance && h.tracker->mode() == TrackerMode::kTrackIntoLeft) {
    // The tracked position's own error e_t (tout.curr_left covariance) moves
    // both current observations together (the right match follows the
    // content at the tracked left pixel), i.e. the current point sideways by
    // Z/f e_t; the stereo matcher only knows its disparity error. Added to Q
    // for this motion only: as next frame's P the point is re-anchored at the
    // tracked pixel, so curr.stereo keeps the stereo covariance.
    for (std::size_t k = 0; k < h.matches.size(); ++k) {
      const std::size_t c = static_cast<std::size_t>(h.matches[k].curr);
      if (c >= h.track_covariance.size()) continue;
      const Eigen::Matrix2d& St = h.track_covariance[c];
      StereoFeature& q = h.Q[k];
      const double z = q.p_cam.z();
      if (!St.allFinite() || !(z > 0.0)) continue;
      Eigen::Matrix<double, 3, 2> J = Eigen::Matrix<double, 3, 2>::Zero();
      J(0, 0) = z / h.camera.fx;
      J(1, 1) = z / h.camera.fy;
      q.covariance += J * St * J.transpose();
      q.left.covariance += St;
      q.right.covariance += St;
    }
  }
  h.inlier.assign(h.matches.size(), 1);
  if (!failure->empty()) return;
  // Steps 4 (rigidity #1) / RANSAC-F: before the fit, per head, in config order.
  RejectionInput rin;
  rin.prev = &h.P;
  rin.curr = &h.Q;
  rin.camera = &h.camera;
  for (auto& r : h.rejectors) {
    if (r->phase() != RejectorPhase::kBeforeFit) continue;
    const int before = CountInliers(h.inlier);
    auto t0 = Clock::now();
    Status st = r->Reject(rin, &h.inlier);
    AddSummary(result, *r, OutlierRejector::kStageKind, h.tag, MsSince(t0), before,
               CountInliers(h.inlier), st);
    if (!st.ok()) {
      *failure = "outlier_rejector " + r->name() + ": " + st.message();
      return;
    }
  }
}

void Pipeline::Impl::SolveChain(const std::vector<StereoFeature>& P,
                                const std::vector<StereoFeature>& Q,
                                const std::vector<std::uint8_t>& inlier,
                                const MotionPrior& prior, MotionEstimate* final_estimate,
                                std::string* failure, MotionResult* result) {
  MotionEstimate previous;
  bool have_previous = false;
  for (auto& solver : solvers) {
    MotionProblem problem;
    problem.prev = &P;
    problem.curr = &Q;
    problem.inlier = &inlier;
    problem.camera = &heads.front().camera;
    problem.initial = have_previous ? &previous : nullptr;
    problem.prior = &prior;
    MotionEstimate estimate;
    auto t0 = Clock::now();
    Status st = solver->Solve(problem, &estimate);
    AddSummary(result, *solver, MotionSolver::kStageKind, "", MsSince(t0), CountInliers(inlier),
               estimate.num_inliers, st);
    if (!st.ok()) {
      *failure = "motion_solver " + solver->name() + ": " + st.message();
      return;
    }
    if (!estimate.success) {
      result->stages.back().message = estimate.failure_reason;
      *failure = "motion_solver " + solver->name() + ": " + estimate.failure_reason;
      return;
    }
    if (!estimate.T_prev_curr.matrix().allFinite()) {
      *failure = "motion_solver " + solver->name() + ": non-finite motion";
      return;
    }
    previous = estimate;
    have_previous = true;
  }
  *final_estimate = previous;
}

void Pipeline::Impl::RefineModel(PipelineHead& h, const std::vector<std::uint8_t>& inlier,
                                 const MotionEstimate& motion) {
  // Step 7 (Doc 6.5 p.30-31): the durable model point P of each track, carried
  // into the current frame with the estimated motion (its uncertainty added),
  // is fused with the new observation Q by information weighting.
  const Eigen::Isometry3d T_curr_prev = motion.T_prev_curr.inverse();
  const Eigen::Matrix3d R = T_curr_prev.linear();
  for (std::size_t i = 0; i < h.matches.size(); ++i) {
    if (!inlier[i]) continue;
    const StereoFeature& p = h.prev.stereo[static_cast<std::size_t>(h.matches[i].prev)];
    StereoFeature& q = h.curr.stereo[static_cast<std::size_t>(h.matches[i].curr)];
    const Eigen::Vector3d pred = T_curr_prev * p.p_cam;
    Eigen::Matrix3d cov_pred = R * p.covariance * R.transpose();
    if (motion.covariance_valid) {
      // p_curr_true ≈ pred + [pred]x dtheta - dt (types.h perturbation).
      Eigen::Matrix<double, 3, 6> J;
      J.leftCols<3>() = Skew(pred);
      J.rightCols<3>() = -Eigen::Matrix3d::Identity();
      cov_pred += J * motion.covariance * J.transpose();
    }
    const Eigen::Matrix3d info_pred = cov_pred.inverse();
    const Eigen::Matrix3d info_obs = q.covariance.inverse();
    if (!info_pred.allFinite() || !info_obs.allFinite()) continue;
    const Eigen::Matrix3d cov = (info_pred + info_obs).inverse();
    if (!cov.allFinite()) continue;
    q.p_cam = cov * (info_pred * pred + info_obs * q.p_cam);
    q.covariance = 0.5 * (cov + cov.transpose());
  }
}

StatusOr<MotionResult> Pipeline::Impl::Process(const std::vector<StereoFrame>& frames) {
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
  const StereoFrame& frame = frames.front();
  const auto t_frame = Clock::now();
  MotionResult result;
  result.frame_index = frame.index;
  // A camera that repeats its previous image while its partner's image
  // changed is frozen: its stereo geometry is wrong, so the frame fails and
  // the head restarts from the next frame (a fully repeated pair is a
  // duplicated frame, which is fine: it measures zero motion).
  std::string frozen;
  for (std::size_t k = 0; k < heads.size(); ++k) {
    PipelineHead& h = heads[k];
    if (has_prev && frozen.empty() && !h.prev.left_pyramid.empty() &&
        !h.prev.right_pyramid.empty()) {
      const bool same_left = cv::norm(frames[k].left, h.prev.left(), cv::NORM_INF) == 0.0;
      const bool same_right = cv::norm(frames[k].right, h.prev.right(), cv::NORM_INF) == 0.0;
      if (same_left != same_right) {
        frozen = std::string(same_left ? "left" : "right") +
                 " image identical to the previous frame's while the other changed (camera "
                 "frozen?)" + h.tag;
      }
    }
  }
  for (std::size_t k = 0; k < heads.size(); ++k) {
    PipelineHead& h = heads[k];
    h.curr.ClearFeatures();
    h.curr.index = frames[k].index;
    h.curr.timestamp = frames[k].timestamp;
    BuildPyramid(frames[k].left, h.pyramid_levels, &h.curr.left_pyramid);
    BuildPyramid(frames[k].right, h.pyramid_levels, &h.curr.right_pyramid);
  }

  if (!has_prev) {
    for (PipelineHead& h : heads) {
      DetectAndMatch(h, {}, &result);
      result.num_features += static_cast<int>(h.curr.stereo.size());
      std::swap(h.prev, h.curr);
    }
    result.success = true;
    result.covariance.setZero();
    result.covariance_valid = true;
    result.T_world_curr = T_world_curr;
    result.total_ms = MsSince(t_frame);
    has_prev = true;
    return result;
  }

  // The motion guess for tracking windows (Doc 6.5 p.5, 20-21): the prior,
  // else constant velocity, else identity.
  TrackingInput tin;
  tin.prediction_covariance.setZero();
  if (frame.prior.valid && !frame.prior.rotation_only) {
    tin.T_prev_curr_predicted = frame.prior.T_prev_curr;
    tin.prediction_covariance = frame.prior.covariance;
    tin.prediction_source = "prior";
  } else if (options.prediction == "constant_velocity" && has_last_motion) {
    tin.T_prev_curr_predicted = last_motion;
    tin.prediction_source = "constant_velocity";
  } else {
    tin.prediction_source = "identity";
  }
  if (frame.prior.valid && frame.prior.rotation_only) {
    tin.T_prev_curr_predicted.linear() = frame.prior.T_prev_curr.linear();
    tin.prediction_source += "+prior_rotation";
  }
  if (tin.prediction_source.rfind("prior", 0) != 0) {
    // Documented default uncertainty of the guess: 0.05 rad, 0.5 m (1 sigma)
    // for constant velocity; 0.1 rad, 1.5 m for identity.
    const bool cv = tin.prediction_source.rfind("constant_velocity", 0) == 0;
    const double sr = cv ? 0.05 : 0.1, st = cv ? 0.5 : 1.5;
    tin.prediction_covariance.diagonal() << sr * sr, sr * sr, sr * sr, st * st, st * st, st * st;
  }

  // Front ends (steps 1-4) per head; then one fit over all heads' points in
  // the reference head's frame (MotionEstimationFusion, Doc 6.5 p.29).
  std::string failure;
  std::vector<StereoFeature> P, Q;
  std::vector<std::uint8_t> inlier;
  std::vector<std::size_t> head_offset;
  if (!frozen.empty()) failure = frozen;
  for (PipelineHead& h : heads) {
    if (!frozen.empty()) {
      // No front end on a frozen frame: nothing is carried to the next one.
      h.matches.clear();
      h.P.clear();
      h.Q.clear();
      h.inlier.clear();
      continue;
    }
    TrackingInput hin = tin;
    hin.prev = &h.prev;
    hin.curr = &h.curr;
    hin.camera = &h.camera;
    const Eigen::Isometry3d T_head_ref = h.T_ref_head.inverse();
    hin.T_prev_curr_predicted = T_head_ref * tin.T_prev_curr_predicted * h.T_ref_head;
    const Matrix6d A = Adjoint(T_head_ref);
    hin.prediction_covariance = A * tin.prediction_covariance * A.transpose();
    std::string head_failure;
    FrontEnd(h, hin, &result, &head_failure);
    if (!head_failure.empty() && failure.empty()) failure = head_failure + h.tag;
    result.num_features += static_cast<int>(h.curr.stereo.size());
    result.num_matches += static_cast<int>(h.matches.size());
    head_offset.push_back(P.size());
    const Eigen::Matrix3d R = h.T_ref_head.linear();
    for (std::size_t i = 0; i < h.P.size(); ++i) {
      StereoFeature p = h.P[i], q = h.Q[i];
      if (heads.size() > 1 && &h != &heads.front()) {
        p.p_cam = h.T_ref_head * p.p_cam;
        q.p_cam = h.T_ref_head * q.p_cam;
        p.covariance = R * p.covariance * R.transpose();
        q.covariance = R * q.covariance * R.transpose();
      }
      P.push_back(p);
      Q.push_back(q);
      inlier.push_back(h.inlier[i]);
    }
  }

  MotionEstimate estimate;
  if (failure.empty() && CountInliers(inlier) < options.min_inliers) {
    failure = "too few temporal matches (" + std::to_string(CountInliers(inlier)) +
              " < min_inliers " + std::to_string(options.min_inliers) + ")";
  }
  if (failure.empty()) SolveChain(P, Q, inlier, frame.prior, &estimate, &failure, &result);
  // Step 8 (rigidity #2, Doc 6.5 p.30): reject on residuals, then refit. The
  // reference head's kAfterFit rejectors see every head's points.
  for (int refit = 0; failure.empty() && refit < options.max_refits; ++refit) {
    bool changed = false;
    RejectionInput rin;
    rin.prev = &P;
    rin.curr = &Q;
    rin.camera = &heads.front().camera;
    rin.motion = &estimate;
    for (auto& r : heads.front().rejectors) {
      if (r->phase() != RejectorPhase::kAfterFit) continue;
      const int before = CountInliers(inlier);
      auto t0 = Clock::now();
      Status st = r->Reject(rin, &inlier);
      const int after = CountInliers(inlier);
      AddSummary(&result, *r, OutlierRejector::kStageKind, "", MsSince(t0), before, after, st);
      if (!st.ok()) {
        failure = "outlier_rejector " + r->name() + ": " + st.message();
        break;
      }
      changed = changed || after != before;
    }
    if (!changed || !failure.empty()) break;
    SolveChain(P, Q, inlier, frame.prior, &estimate, &failure, &result);
  }
  const int n_inliers = CountInliers(inlier);
  if (failure.empty() && n_inliers < options.min_inliers) {
    failure = "too few inliers (" + std::to_string(n_inliers) + " < min_inliers " +
              std::to_string(options.min_inliers) + ")";
  }

  if (failure.empty()) {
    result.success = true;
    result.T_prev_curr = estimate.T_prev_curr;
    result.covariance = estimate.covariance;
    result.covariance_valid = estimate.covariance_valid;
    result.num_inliers = n_inliers;
    last_motion = estimate.T_prev_curr;
    has_last_motion = true;
    if (options.model_refinement) {
      for (std::size_t k = 0; k < heads.size(); ++k) {
        PipelineHead& h = heads[k];
        MotionEstimate motion_h = estimate;
        const Eigen::Isometry3d T_head_ref = h.T_ref_head.inverse();
        motion_h.T_prev_curr = T_head_ref * estimate.T_prev_curr * h.T_ref_head;
        const Matrix6d A = Adjoint(T_head_ref);
        motion_h.covariance = A * estimate.covariance * A.transpose();
        std::vector<std::uint8_t> head_inlier(inlier.begin() + static_cast<long>(head_offset[k]),
                                              inlier.begin() + static_cast<long>(head_offset[k] + h.matches.size()));
        RefineModel(h, head_inlier, motion_h);
      }
    }
  } else {
    // Losing track is data, not an error: report it, use the fallback motion.
    result.success = false;
    result.failure_reason = failure;
    result.covariance_valid = false;
    result.num_inliers = 0;
    std::string fb = options.fallback;
    if (fb == "prior" && !(frame.prior.valid && !frame.prior.rotation_only)) {
      fb = "constant_velocity";
    }
    if (fb == "prior") {
      result.T_prev_curr = frame.prior.T_prev_curr;
    } else if (fb == "constant_velocity" && has_last_motion) {
      result.T_prev_curr = last_motion;
    } else {
      fb = "identity";
      result.T_prev_curr.setIdentity();
    }
    result.fallback = fb;
  }
  T_world_curr = T_world_curr * result.T_prev_curr;
  // Keep the rotation exactly orthonormal over long runs.
  T_world_curr.linear() = NearestRotation(T_world_curr.linear());
  result.T_world_curr = T_world_curr;
  result.total_ms = MsSince(t_frame);
  for (PipelineHead& h : heads) std::swap(h.prev, h.curr);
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
  const PipelineHead& h = impl_->heads.front();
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
  const PipelineHead& h0 = impl_->heads.front();
  write_stage("detector", *h0.detector);
  write_stage("stereo_matcher", *h0.matcher);
  write_stage("tracker", *h0.tracker);
  fs << "outlier_rejectors" << "[";
  for (const auto& r : h0.rejectors) write_stage(nullptr, *r);
  fs << "]";
  fs << "motion_solvers" << "[";
  for (const auto& s : impl_->solvers) write_stage(nullptr, *s);
  fs << "]";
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

Status PipelineBuilder::FromConfig(const ConfigNode& root) {
  if (!root.IsMap()) return InvalidArgumentError(root.Where() + ": expected a map at the top level");
  static const char* kKeys[] = {"plugins", "pipeline", "camera", "detector", "stereo_matcher",
                                "tracker", "outlier_rejectors", "motion_solvers"};
  for (const std::string& key : root.Keys()) {
    bool known = false;
    for (const char* k : kKeys) known = known || key == k;
    if (!known) {
      return InvalidArgumentError(root.Where(key) + ": unknown key '" + key +
                                  "' (known keys: plugins, pipeline, camera, detector, "
                                  "stereo_matcher, tracker, outlier_rejectors, motion_solvers)");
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
  auto impl = std::make_unique<Pipeline::Impl>();
  impl->options = s.options;
  impl->solvers = std::move(s.solvers);
  impl->plugins = s.plugins;
  auto finish_head = [](PipelineHead* h) {
    int levels = 1;
    levels = std::max(levels, h->detector->RequiredPyramidLevels());
    levels = std::max(levels, h->matcher->RequiredPyramidLevels());
    levels = std::max(levels, h->tracker->RequiredPyramidLevels());
    h->pyramid_levels = std::min(levels, 8);
  };
  PipelineHead h0;
  h0.camera = s.camera;
  h0.detector = std::move(s.detector);
  h0.matcher = std::move(s.matcher);
  h0.tracker = std::move(s.tracker);
  h0.rejectors = std::move(s.rejectors);
  finish_head(&h0);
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
      cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
      fs << "o" << "{";
      solver->WriteOptions(&fs);
      fs << "}";
      const std::string yaml = fs.releaseAndGetString();
      if (yaml.find("residual: reprojection") != std::string::npos) {
        return FailedPreconditionError("motion_solver '" + solver->name() +
                                       "' uses reprojection residuals, which a multi-head "
                                       "(fusion) pipeline does not support; use residual: \"3d\"");
      }
    }
    for (std::size_t k = 0; k < s.extra_heads.size(); ++k) {
      PipelineHead h;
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
      finish_head(&h);
      impl->heads.push_back(std::move(h));
    }
  }
  state_ = std::make_unique<State>();
  return Pipeline(std::move(impl));
}

}  // namespace vo
