// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// One stereo head's front end (Doc 6.5 steps 1-4, Johansson 3.4-3.7): its
// camera, its stages, its previous and current FrameState, and the
// correspondences it hands to the fit. Tracking is split from detection so
// that several motion hypotheses can be tried (Attempt) before one is adopted
// (Commit): in the JPL flow the tracked features decide which cells need new
// features, in the Johansson flow the current features exist before tracking.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "detector/blur_measure.h"
#include "vo/camera.h"
#include "vo/detector.h"
#include "vo/frame_state.h"
#include "vo/motion_solver.h"
#include "vo/outlier_rejector.h"
#include "vo/parallel.h"
#include "vo/pipeline.h"
#include "vo/stereo_matcher.h"
#include "vo/tracker.h"

namespace vo {
namespace internal {

/// Previous <-> current correspondences of one head, in its camera frame.
struct Correspondences {
  std::vector<TemporalMatch> matches;  ///< indices into prev.stereo / curr.stereo
  std::vector<StereoFeature> P, Q;     ///< matched previous / current features
  std::vector<std::uint8_t> inlier;    ///< after the kBeforeFit rejectors
  int NumInliers() const;
  void clear();
};

/// What tracking under one motion hypothesis produced for one head.
struct TrackAttempt {
  Correspondences c;
  /// kTrackIntoLeft: the tracked, re-matched features (they become the first
  /// entries of curr.stereo on Commit) and the tracked left positions.
  std::vector<StereoFeature> tracked;
  FeatureSet tracked_left;
  std::vector<StageSummary> summaries;
  Status status;  ///< a stage error (the frame fails)
};

class HeadFrontEnd {
 public:
  StereoCamera camera;
  Eigen::Isometry3d T_ref_head = Eigen::Isometry3d::Identity();
  std::unique_ptr<Detector> detector;
  std::unique_ptr<StereoMatcher> matcher;
  std::unique_ptr<Tracker> tracker;
  std::vector<std::unique_ptr<OutlierRejector>> rejectors;
  int pyramid_levels = 1;
  std::string tag;  ///< "" for head 0, "[k]" for head k (stage summaries)
  /// The pipeline's runner (`threads:`), also given to the stages; nullptr:
  /// serial.
  const TaskRunner* tasks = nullptr;
  FrameState prev;
  FrameState curr;
  /// PipelineOptions::blur_floor; > 0: each left image's sharpness is
  /// measured in BeginFrame and the floor added in Attempt.
  double blur_floor = 0.0;

  /// Sets the pyramid depth from the stages' needs.
  void FinishSetup();
  /// New current frame: pyramids built (buffers reused), features cleared.
  void BeginFrame(const StereoFrame& frame);
  /// Detects and stereo-matches features everywhere (first frame, or a
  /// re-bootstrap after a failure).
  Status Bootstrap(std::vector<StageSummary>* summaries);
  /// Work that does not depend on the motion hypothesis: in the Johansson
  /// flow (kMatchStereoFeatures) detection and stereo matching of the
  /// current frame; nothing in the JPL flow.
  Status PrepareCurrent(std::vector<StageSummary>* summaries);
  /// Tracks prev -> curr under `input`'s prediction and applies the
  /// kBeforeFit rejectors; does not change curr.
  void Attempt(const TrackingInput& input, const PipelineOptions& options, TrackAttempt* out);
  /// Adopts an attempt: its correspondences become this frame's; in the JPL
  /// flow its tracked features enter curr.stereo and new features are
  /// detected in the cells they leave free (Doc 6.5 p.9).
  Status Commit(TrackAttempt* attempt, std::vector<StageSummary>* summaries);
  /// No correspondences this frame (frozen camera, failed stage).
  void ClearCorrespondences() { corr_.clear(); }
  const Correspondences& correspondences() const { return corr_; }
  /// Step 7 (Doc 6.5 p.30-31): fuses the durable model point of each inlier
  /// track into its current observation. `motion` is in this head's frame.
  void RefineModel(const std::vector<std::uint8_t>& inlier, const MotionEstimate& motion);
  /// The current frame becomes the previous one (swap, no copy).
  void EndFrame() {
    std::swap(prev, curr);
    std::swap(prev_sharpness_, curr_sharpness_);
  }
  /// Per-axis pixel sigma the last Attempt added to its current observations
  /// (PipelineOptions::blur_floor; zero: none).
  const Eigen::Vector2d& blur_floor_px() const { return blur_floor_px_; }
  void Reset();

 private:
  Status DetectAndMatch(const std::vector<Feature2D>& retained,
                        std::vector<StageSummary>* summaries);
  void RematchTracked(const TrackingOutput& tout, const PipelineOptions& options,
                      TrackAttempt* out);
  void KeepMatches(const TrackingOutput& tout, const PipelineOptions& options, TrackAttempt* out);
  void RejectBeforeFit(TrackAttempt* out);
  void AddBlurFloor(Correspondences* c);

  std::int64_t next_track_id_ = 0;
  AxisSharpness prev_sharpness_, curr_sharpness_;
  Eigen::Vector2d blur_floor_px_ = Eigen::Vector2d::Zero();
  Correspondences corr_;
  std::vector<StereoFeature> fresh_matched_;  // scratch
};

}  // namespace internal
}  // namespace vo
