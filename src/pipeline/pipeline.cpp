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
  if (!stage.ok()) return stage.status().WithContext(node.Where());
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
  StereoCamera camera;
  PipelineOptions options;
  std::unique_ptr<Detector> detector;
  std::unique_ptr<StereoMatcher> matcher;
  std::unique_ptr<Tracker> tracker;
  std::vector<std::unique_ptr<OutlierRejector>> rejectors;
  std::vector<std::unique_ptr<MotionSolver>> solvers;
  std::vector<std::string> plugins;
  int pyramid_levels = 1;

  FrameState prev;
  FrameState curr;
  bool has_prev = false;
  Eigen::Isometry3d T_world_curr = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d last_motion = Eigen::Isometry3d::Identity();
  bool has_last_motion = false;
  std::int64_t next_track_id = 0;

  StatusOr<MotionResult> Process(const StereoFrame& frame);
  void DetectAndMatch(const std::vector<Feature2D>& retained, MotionResult* result);
  void SolveChain(const std::vector<StereoFeature>& P, const std::vector<StereoFeature>& Q,
                  const std::vector<std::uint8_t>& inlier, const MotionPrior& prior,
                  MotionEstimate* final_estimate, std::string* failure, MotionResult* result);
  void RefineModel(const std::vector<TemporalMatch>& matches,
                   const std::vector<std::uint8_t>& inlier, const MotionEstimate& motion);
  void Reset() {
    prev = FrameState();
    curr = FrameState();
    has_prev = false;
    T_world_curr.setIdentity();
    last_motion.setIdentity();
    has_last_motion = false;
    next_track_id = 0;
    detector->Reset();
    matcher->Reset();
    tracker->Reset();
    for (auto& r : rejectors) r->Reset();
    for (auto& s : solvers) s->Reset();
  }
};

namespace {

void AddSummary(MotionResult* result, const Stage& stage, const char* kind, double ms, int in,
                int out, const Status& status) {
  StageSummary s;
  s.stage = kind;
  s.name = stage.name();
  s.ms = ms;
  s.input_count = in;
  s.output_count = out;
  if (!status.ok()) s.message = status.message();
  result->stages.push_back(std::move(s));
}

}  // namespace

void Pipeline::Impl::DetectAndMatch(const std::vector<Feature2D>& retained,
                                    MotionResult* result) {
  // Step 3: detect new features in the left image, skipping retained ones
  // (Doc 6.5 p.9), then stereo-match them (Doc 6.5 p.10-18 / Johansson 3.6).
  FeatureSet fresh;
  auto t0 = Clock::now();
  Status st = detector->Detect(curr.left_pyramid, ImageSide::kLeft, retained, &fresh);
  if (matcher->NeedsRightFeatures() && st.ok()) {
    st = detector->Detect(curr.right_pyramid, ImageSide::kRight, {}, &curr.right_features);
  }
  AddSummary(result, *detector, Detector::kStageKind, MsSince(t0),
             static_cast<int>(retained.size()),
             static_cast<int>(fresh.size() + curr.right_features.size()), st);
  if (!st.ok()) return;
  for (Feature2D& f : fresh.features) {
    f.track_id = next_track_id++;
    f.age = 0;
  }
  std::vector<StereoFeature> matched;
  t0 = Clock::now();
  st = matcher->Match(curr, camera, fresh, &matched);
  AddSummary(result, *matcher, StereoMatcher::kStageKind, MsSince(t0),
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
    problem.camera = &camera;
    problem.initial = have_previous ? &previous : nullptr;
    problem.prior = &prior;
    MotionEstimate estimate;
    auto t0 = Clock::now();
    Status st = solver->Solve(problem, &estimate);
    const int n_in = static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
    AddSummary(result, *solver, MotionSolver::kStageKind, MsSince(t0), n_in,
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

void Pipeline::Impl::RefineModel(const std::vector<TemporalMatch>& matches,
                                 const std::vector<std::uint8_t>& inlier,
                                 const MotionEstimate& motion) {
  // Step 7 (Doc 6.5 p.30-31): the durable model point P of each track, carried
  // into the current frame with the estimated motion (its uncertainty added),
  // is fused with the new observation Q by information weighting.
  const Eigen::Isometry3d T_curr_prev = motion.T_prev_curr.inverse();
  const Eigen::Matrix3d R = T_curr_prev.linear();
  for (std::size_t i = 0; i < matches.size(); ++i) {
    if (!inlier[i]) continue;
    const StereoFeature& p = prev.stereo[static_cast<std::size_t>(matches[i].prev)];
    StereoFeature& q = curr.stereo[static_cast<std::size_t>(matches[i].curr)];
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
    const Eigen::Matrix3d info = info_pred + info_obs;
    if (!info_pred.allFinite() || !info_obs.allFinite()) continue;
    const Eigen::Matrix3d cov = info.inverse();
    if (!cov.allFinite()) continue;
    q.p_cam = cov * (info_pred * pred + info_obs * q.p_cam);
    q.covariance = 0.5 * (cov + cov.transpose());
  }
}

StatusOr<MotionResult> Pipeline::Impl::Process(const StereoFrame& frame) {
  VO_RETURN_IF_ERROR(camera.ValidateImages(frame.left, frame.right)
                         .WithContext("frame " + std::to_string(frame.index)));
  const auto t_frame = Clock::now();
  MotionResult result;
  result.frame_index = frame.index;

  curr.ClearFeatures();
  curr.index = frame.index;
  curr.timestamp = frame.timestamp;
  BuildPyramid(frame.left, pyramid_levels, &curr.left_pyramid);
  BuildPyramid(frame.right, pyramid_levels, &curr.right_pyramid);

  if (!has_prev) {
    DetectAndMatch({}, &result);
    result.success = true;
    result.covariance.setZero();
    result.covariance_valid = true;
    result.T_world_curr = T_world_curr;
    result.num_features = static_cast<int>(curr.stereo.size());
    result.total_ms = MsSince(t_frame);
    std::swap(prev, curr);
    has_prev = true;
    return result;
  }

  // The motion guess for tracking windows (Doc 6.5 p.5, 20-21): the prior,
  // else constant velocity, else identity.
  TrackingInput tin;
  tin.prev = &prev;
  tin.curr = &curr;
  tin.camera = &camera;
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
  if (tin.prediction_source != "prior") {
    // Documented default uncertainty of the guess: 0.05 rad, 0.5 m (1 sigma)
    // for constant velocity; 0.1 rad, 1.5 m for identity.
    const bool cv = tin.prediction_source.rfind("constant_velocity", 0) == 0;
    const double sr = cv ? 0.05 : 0.1, st = cv ? 0.5 : 1.5;
    tin.prediction_covariance.diagonal() << sr * sr, sr * sr, sr * sr, st * st, st * st, st * st;
  }

  std::vector<TemporalMatch> matches;
  std::string failure;
  TrackingOutput tout;
  if (tracker->mode() == TrackerMode::kTrackIntoLeft) {
    // Step 3 of Doc 6.5: track into the new left image, re-match stereo.
    auto t0 = Clock::now();
    Status st = tracker->Track(tin, &tout);
    AddSummary(&result, *tracker, Tracker::kStageKind, MsSince(t0),
               static_cast<int>(prev.stereo.size()), static_cast<int>(tout.matches.size()), st);
    if (!st.ok()) failure = "tracker " + tracker->name() + ": " + st.message();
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
      st = matcher->Match(curr, camera, tracked, &stereo);
      AddSummary(&result, *matcher, StereoMatcher::kStageKind, MsSince(t0),
                 static_cast<int>(tracked.size()), static_cast<int>(stereo.size()), st);
      if (!st.ok()) failure = "stereo_matcher " + matcher->name() + ": " + st.message();
    }
    for (StereoFeature& s : stereo) {
      if (s.left_index < 0 || s.left_index >= static_cast<int>(tracked.size())) continue;
      const Feature2D& f = tracked.features[static_cast<std::size_t>(s.left_index)];
      if (options.max_track_age > 0 && f.age > options.max_track_age) continue;
      s.track_id = f.track_id;
      s.left.track_id = f.track_id;
      s.left.age = f.age;
      matches.push_back({tout.matches[static_cast<std::size_t>(s.left_index)].prev,
                         static_cast<int>(curr.stereo.size())});
      curr.stereo.push_back(s);
    }
    curr.left_features = tracked;
  }

  std::vector<Feature2D> retained;
  for (const StereoFeature& s : curr.stereo) retained.push_back(s.left);
  DetectAndMatch(retained, &result);

  if (tracker->mode() == TrackerMode::kMatchStereoFeatures) {
    auto t0 = Clock::now();
    Status st = tracker->Track(tin, &tout);
    AddSummary(&result, *tracker, Tracker::kStageKind, MsSince(t0),
               static_cast<int>(prev.stereo.size()), static_cast<int>(tout.matches.size()), st);
    if (!st.ok()) failure = "tracker " + tracker->name() + ": " + st.message();
    for (const TemporalMatch& m : tout.matches) {
      if (m.curr < 0 || m.curr >= static_cast<int>(curr.stereo.size())) continue;
      const StereoFeature& p = prev.stereo[static_cast<std::size_t>(m.prev)];
      StereoFeature& q = curr.stereo[static_cast<std::size_t>(m.curr)];
      const int age = p.left.age + 1;
      if (options.max_track_age > 0 && age > options.max_track_age) continue;
      q.track_id = p.track_id;
      q.left.track_id = p.track_id;
      q.left.age = age;
      matches.push_back(m);
    }
  }

  result.num_features = static_cast<int>(curr.stereo.size());
  result.num_matches = static_cast<int>(matches.size());

  std::vector<StereoFeature> P, Q;
  P.reserve(matches.size());
  Q.reserve(matches.size());
  for (const TemporalMatch& m : matches) {
    P.push_back(prev.stereo[static_cast<std::size_t>(m.prev)]);
    Q.push_back(curr.stereo[static_cast<std::size_t>(m.curr)]);
  }
  std::vector<std::uint8_t> inlier(matches.size(), 1);

  MotionEstimate estimate;
  if (failure.empty() && static_cast<int>(matches.size()) < options.min_inliers) {
    failure = "too few temporal matches (" + std::to_string(matches.size()) + " < min_inliers " +
              std::to_string(options.min_inliers) + ")";
  }
  if (failure.empty()) {
    RejectionInput rin;
    rin.prev = &P;
    rin.curr = &Q;
    rin.camera = &camera;
    // Steps 4 (rigidity #1) / RANSAC-F: before the fit, in config order.
    for (auto& r : rejectors) {
      if (r->phase() != RejectorPhase::kBeforeFit) continue;
      const int before = static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
      auto t0 = Clock::now();
      Status st = r->Reject(rin, &inlier);
      const int after = static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
      AddSummary(&result, *r, OutlierRejector::kStageKind, MsSince(t0), before, after, st);
      if (!st.ok()) {
        failure = "outlier_rejector " + r->name() + ": " + st.message();
        break;
      }
    }
  }
  if (failure.empty()) {
    SolveChain(P, Q, inlier, frame.prior, &estimate, &failure, &result);
  }
  // Step 8 (rigidity #2, Doc 6.5 p.30): reject on residuals, then refit.
  for (int refit = 0; failure.empty() && refit < options.max_refits; ++refit) {
    bool changed = false;
    RejectionInput rin;
    rin.prev = &P;
    rin.curr = &Q;
    rin.camera = &camera;
    rin.motion = &estimate;
    for (auto& r : rejectors) {
      if (r->phase() != RejectorPhase::kAfterFit) continue;
      const int before = static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
      auto t0 = Clock::now();
      Status st = r->Reject(rin, &inlier);
      const int after = static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
      AddSummary(&result, *r, OutlierRejector::kStageKind, MsSince(t0), before, after, st);
      if (!st.ok()) {
        failure = "outlier_rejector " + r->name() + ": " + st.message();
        break;
      }
      changed = changed || after != before;
    }
    if (!changed || !failure.empty()) break;
    SolveChain(P, Q, inlier, frame.prior, &estimate, &failure, &result);
  }
  const int n_inliers = static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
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
    if (options.model_refinement) RefineModel(matches, inlier, estimate);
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
  std::swap(prev, curr);
  return result;
}

// ---------------------------------------------------------------------------
// Pipeline

Pipeline::Pipeline(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Pipeline::Pipeline(Pipeline&&) noexcept = default;
Pipeline& Pipeline::operator=(Pipeline&&) noexcept = default;
Pipeline::~Pipeline() = default;

StatusOr<MotionResult> Pipeline::Process(const StereoFrame& frame) { return impl_->Process(frame); }
Eigen::Isometry3d Pipeline::T_world_curr() const { return impl_->T_world_curr; }
const StereoCamera& Pipeline::camera() const { return impl_->camera; }
void Pipeline::Reset() { impl_->Reset(); }
const std::vector<StereoFeature>& Pipeline::CurrentFeatures() const {
  return impl_->has_prev ? impl_->prev.stereo : impl_->curr.stereo;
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
  write_stage("detector", *impl_->detector);
  write_stage("stereo_matcher", *impl_->matcher);
  write_stage("tracker", *impl_->tracker);
  fs << "outlier_rejectors" << "[";
  for (const auto& r : impl_->rejectors) write_stage(nullptr, *r);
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
  impl->camera = s.camera;
  impl->options = s.options;
  impl->detector = std::move(s.detector);
  impl->matcher = std::move(s.matcher);
  impl->tracker = std::move(s.tracker);
  impl->rejectors = std::move(s.rejectors);
  impl->solvers = std::move(s.solvers);
  impl->plugins = s.plugins;
  int levels = 1;
  levels = std::max(levels, impl->detector->RequiredPyramidLevels());
  levels = std::max(levels, impl->matcher->RequiredPyramidLevels());
  levels = std::max(levels, impl->tracker->RequiredPyramidLevels());
  impl->pyramid_levels = std::min(levels, 8);
  state_ = std::make_unique<State>();
  return Pipeline(std::move(impl));
}

}  // namespace vo
