// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "pipeline/front_end.h"

#include <algorithm>
#include <limits>
#include <utility>

#include "pipeline/blur_floor.h"
#include "pipeline/observation_shift.h"
#include "pipeline/stage_call.h"
#include "vo/geometry/so3.h"

namespace vo {
namespace internal {

int Correspondences::NumInliers() const {
  return static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
}

void Correspondences::clear() {
  matches.clear();
  P.clear();
  Q.clear();
  inlier.clear();
}

void HeadFrontEnd::FinishSetup() {
  int levels = 1;
  levels = std::max(levels, detector->RequiredPyramidLevels());
  levels = std::max(levels, matcher->RequiredPyramidLevels());
  levels = std::max(levels, tracker->RequiredPyramidLevels());
  pyramid_levels = std::min(levels, 8);
}

void HeadFrontEnd::BeginFrame(const StereoFrame& frame) {
  curr.ClearFeatures();
  curr.index = frame.index;
  curr.timestamp = frame.timestamp;
  const TaskRunner& runner = tasks != nullptr ? *tasks : SerialTaskRunner();
  runner.Run(2, [&](int k) {
    if (k == 0) {
      BuildPyramid(frame.left, pyramid_levels, &curr.left_pyramid);
    } else {
      BuildPyramid(frame.right, pyramid_levels, &curr.right_pyramid);
    }
  });
  if (blur_floor > 0.0) curr_sharpness_ = MeasureAxisSharpness(frame.left);
  corr_.clear();
}

void HeadFrontEnd::Reset() {
  prev = FrameState();
  curr = FrameState();
  detector->Reset();
  matcher->Reset();
  tracker->Reset();
  for (auto& r : rejectors) r->Reset();
  next_track_id_ = 0;
  prev_sharpness_ = curr_sharpness_ = AxisSharpness();
  blur_floor_px_.setZero();
  corr_.clear();
}

Status HeadFrontEnd::Bootstrap(std::vector<StageSummary>* summaries) {
  curr.ClearFeatures();
  corr_.clear();
  return DetectAndMatch({}, summaries);
}

Status HeadFrontEnd::PrepareCurrent(std::vector<StageSummary>* summaries) {
  if (tracker->mode() != TrackerMode::kMatchStereoFeatures) return OkStatus();
  return DetectAndMatch({}, summaries);
}

Status HeadFrontEnd::DetectAndMatch(const std::vector<Feature2D>& retained,
                                    std::vector<StageSummary>* summaries) {
  // Steps 1-2: detect new features in the left image, skipping retained ones
  // (Doc 6.5 p.9), then stereo-match them (Doc 6.5 p.10-18 / Johansson 3.6).
  FeatureSet fresh;
  VO_RETURN_IF_ERROR(CallStage(
      *detector, Detector::kStageKind, tag, static_cast<int>(retained.size()), summaries,
      [&] {
        if (matcher->NeedsRightFeatures()) {
          return detector->DetectStereo(curr.left_pyramid, curr.right_pyramid, retained, &fresh,
                                        &curr.right_features);
        }
        return detector->Detect(curr.left_pyramid, ImageSide::kLeft, retained, &fresh);
      },
      [&] { return static_cast<int>(fresh.size() + curr.right_features.size()); }));
  for (Feature2D& f : fresh.features) {
    f.track_id = next_track_id_++;
    f.age = 0;
  }
  std::vector<StereoFeature>& matched = fresh_matched_;
  matched.clear();
  VO_RETURN_IF_ERROR(CallStage(
      *matcher, StereoMatcher::kStageKind, tag, static_cast<int>(fresh.size()), summaries,
      [&] { return matcher->Match(curr, camera, fresh, &matched); },
      [&] { return static_cast<int>(matched.size()); }));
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
  curr.left_features.level = std::max(curr.left_features.level, fresh.level);
  if (keep_descriptors) {
    curr.left_features.descriptors = fresh.descriptors;
  } else {
    // Tracked features carry no descriptors: rows could not stay aligned.
    curr.left_features.descriptors.release();
  }
  return OkStatus();
}

void HeadFrontEnd::Attempt(const TrackingInput& input, const PipelineOptions& options,
                           TrackAttempt* out) {
  out->c.clear();
  out->tracked.clear();
  out->tracked_left.clear();
  out->summaries.clear();
  out->status = OkStatus();
  // Step 3 of Doc 6.5 (track into the new left image) or Johansson 3.6
  // (match the previous stereo features to the current ones).
  TrackingOutput tout;
  out->status = CallStage(
      *tracker, Tracker::kStageKind, tag, static_cast<int>(prev.stereo.size()), &out->summaries,
      [&] { return tracker->Track(input, &tout); },
      [&] { return static_cast<int>(tout.matches.size()); });
  if (out->status.ok() && tracker->mode() == TrackerMode::kTrackIntoLeft) {
    RematchTracked(tout, options, out);
  } else if (out->status.ok()) {
    KeepMatches(tout, options, out);
  }
  Correspondences& c = out->c;
  AddBlurFloor(&c);
  c.inlier.assign(c.matches.size(), 1);
  if (out->status.ok()) RejectBeforeFit(out);
}

void HeadFrontEnd::AddBlurFloor(Correspondences* c) {
  blur_floor_px_ = BlurFloorSigma(prev_sharpness_, curr_sharpness_, blur_floor);
  if (blur_floor_px_.isZero()) return;
  const Eigen::Matrix2d S = blur_floor_px_.cwiseAbs2().asDiagonal();
  for (StereoFeature& q : c->Q) AddCommonShiftCovariance(S, camera, &q);
}

void HeadFrontEnd::RematchTracked(const TrackingOutput& tout, const PipelineOptions& options,
                                  TrackAttempt* out) {
  // The JPL re-match: the tracked left positions are stereo-matched again.
  FeatureSet& tracked = out->tracked_left;
  for (std::size_t i = 0; i < tout.matches.size(); ++i) {
    const StereoFeature& p = prev.stereo[static_cast<std::size_t>(tout.matches[i].prev)];
    Feature2D f = tout.curr_left[i];
    f.track_id = p.track_id;
    f.age = p.left.age + 1;
    tracked.features.push_back(f);
  }
  std::vector<StereoFeature> stereo;
  out->status = CallStage(
      *matcher, StereoMatcher::kStageKind, tag, static_cast<int>(tracked.size()), &out->summaries,
      [&] { return matcher->Match(curr, camera, tracked, &stereo); },
      [&] { return static_cast<int>(stereo.size()); });
  if (!out->status.ok()) return;
  Correspondences& c = out->c;
  for (StereoFeature& s : stereo) {
    if (s.left_index < 0 || s.left_index >= static_cast<int>(tracked.size())) continue;
    const Feature2D& f = tracked.features[static_cast<std::size_t>(s.left_index)];
    if (options.max_track_age > 0 && f.age > options.max_track_age) continue;
    s.track_id = f.track_id;
    s.left.track_id = f.track_id;
    s.left.age = f.age;
    const int prev_index = tout.matches[static_cast<std::size_t>(s.left_index)].prev;
    c.matches.push_back({prev_index, static_cast<int>(out->tracked.size())});
    out->tracked.push_back(s);
    c.P.push_back(prev.stereo[static_cast<std::size_t>(prev_index)]);
    StereoFeature q = s;
    if (options.add_tracking_covariance) {
      // The tracked position's own error e_t (f.covariance) moves both
      // current observations together (the right match follows the content
      // at the tracked left pixel), i.e. the current point sideways by Z/f
      // e_t; the stereo matcher only knows its disparity error. Added to Q
      // for this motion only: as next frame's P the point is re-anchored at
      // the tracked pixel, so curr.stereo keeps the stereo covariance.
      AddCommonShiftCovariance(f.covariance, camera, &q);
    }
    c.Q.push_back(q);
  }
}

void HeadFrontEnd::KeepMatches(const TrackingOutput& tout, const PipelineOptions& options,
                               TrackAttempt* out) {
  Correspondences& c = out->c;
  for (std::size_t i = 0; i < tout.matches.size(); ++i) {
    const TemporalMatch& m = tout.matches[i];
    if (m.curr < 0 || m.curr >= static_cast<int>(curr.stereo.size())) continue;
    if (m.prev < 0 || m.prev >= static_cast<int>(prev.stereo.size())) continue;
    const StereoFeature& p = prev.stereo[static_cast<std::size_t>(m.prev)];
    if (options.max_track_age > 0 && p.left.age + 1 > options.max_track_age) continue;
    c.matches.push_back(m);
    c.P.push_back(p);
    StereoFeature q = curr.stereo[static_cast<std::size_t>(m.curr)];
    if (i < tout.curr_offset.size()) ShiftObservation(tout.curr_offset[i], camera, &q);
    if (i < tout.curr_right_offset.size()) {
      ShiftRightObservation(tout.curr_right_offset[i] - tout.curr_offset[i], &q);
    }
    c.Q.push_back(q);
  }
}

void HeadFrontEnd::RejectBeforeFit(TrackAttempt* out) {
  // Steps 4 (rigidity #1) / RANSAC-F: before the fit, per head, in config order.
  Correspondences& c = out->c;
  RejectionInput rin;
  rin.prev = &c.P;
  rin.curr = &c.Q;
  rin.camera = &camera;
  for (auto& r : rejectors) {
    if (r->phase() != RejectorPhase::kBeforeFit) continue;
    out->status = CallStage(
        *r, OutlierRejector::kStageKind, tag, c.NumInliers(), &out->summaries,
        [&] { return r->Reject(rin, &c.inlier); }, [&] { return c.NumInliers(); });
    if (!out->status.ok()) return;
  }
}

Status HeadFrontEnd::Commit(TrackAttempt* attempt, std::vector<StageSummary>* summaries) {
  corr_ = std::move(attempt->c);
  if (tracker->mode() == TrackerMode::kTrackIntoLeft) {
    // The tracked features are the first entries of curr.stereo (the matches
    // index them so); new features fill the cells they leave free.
    curr.stereo = std::move(attempt->tracked);
    curr.left_features = std::move(attempt->tracked_left);
    std::vector<Feature2D> retained;
    retained.reserve(curr.stereo.size());
    for (const StereoFeature& s : curr.stereo) retained.push_back(s.left);
    VO_RETURN_IF_ERROR(DetectAndMatch(retained, summaries));
  } else {
    // Propagate track identity to the matched current features.
    for (const TemporalMatch& m : corr_.matches) {
      const StereoFeature& p = prev.stereo[static_cast<std::size_t>(m.prev)];
      StereoFeature& q = curr.stereo[static_cast<std::size_t>(m.curr)];
      q.track_id = p.track_id;
      q.left.track_id = p.track_id;
      q.left.age = p.left.age + 1;
    }
    for (std::size_t k = 0; k < corr_.matches.size(); ++k) {
      // Q keeps the tracker's offset (KeepMatches); only the identity is new.
      const StereoFeature& q = curr.stereo[static_cast<std::size_t>(corr_.matches[k].curr)];
      corr_.Q[k].track_id = q.track_id;
      corr_.Q[k].left.track_id = q.left.track_id;
      corr_.Q[k].left.age = q.left.age;
    }
  }
  return OkStatus();
}

void HeadFrontEnd::RefineModel(const std::vector<std::uint8_t>& inlier,
                               const MotionEstimate& motion) {
  // Step 7 (Doc 6.5 p.30-31): the durable model point P of each track, carried
  // into the current frame with the estimated motion (its uncertainty added),
  // is fused with the new observation Q by information weighting.
  const Eigen::Isometry3d T_curr_prev = motion.T_prev_curr.inverse();
  const Eigen::Matrix3d R = T_curr_prev.linear();
  for (std::size_t i = 0; i < corr_.matches.size() && i < inlier.size(); ++i) {
    if (!inlier[i]) continue;
    const StereoFeature& p = prev.stereo[static_cast<std::size_t>(corr_.matches[i].prev)];
    StereoFeature& q = curr.stereo[static_cast<std::size_t>(corr_.matches[i].curr)];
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

void AddStageSummary(const Stage& stage, const char* kind, const std::string& tag, double ms,
                     int in, int out, const std::string& message,
                     std::vector<StageSummary>* summaries) {
  StageSummary s;
  s.stage = std::string(kind) + tag;
  s.name = stage.name();
  s.ms = ms;
  s.input_count = in;
  s.output_count = out;
  s.message = message;
  summaries->push_back(std::move(s));
}

}  // namespace internal
}  // namespace vo
