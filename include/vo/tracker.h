// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#pragma once

#include <string>
#include <vector>

#include "vo/camera.h"
#include "vo/frame_state.h"
#include "vo/stage.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {

/// What a Tracker produces, which fixes where the pipeline calls it.
enum class TrackerMode {
  /// JPL flow (Doc 6.5 p.20-21): find each previous stereo feature in the
  /// CURRENT LEFT image. Called before detection in the current frame; the
  /// pipeline then stereo-matches the tracked positions into the right image.
  kTrackIntoLeft,
  /// Johansson flow (3.6): match the previous frame's stereo features to the
  /// current frame's stereo features (both already triangulated).
  kMatchStereoFeatures,
};

struct TrackingInput {
  const FrameState* prev = nullptr;  ///< previous frame, stereo filled
  const FrameState* curr = nullptr;  ///< current frame (pyramids; stereo filled
                                     ///< only in kMatchStereoFeatures mode)
  const StereoCamera* camera = nullptr;
  /// Predicted motion and its covariance (same convention as MotionResult).
  Eigen::Isometry3d T_prev_curr_predicted = Eigen::Isometry3d::Identity();
  Matrix6d prediction_covariance = Matrix6d::Identity();
  PredictionSource prediction_source = PredictionSource::kZeroMotion;
  /// True when the prediction's rotation came from a rotation-only prior
  /// (gyro) while its translation came from `prediction_source`.
  bool prior_rotation = false;
};

struct TrackingOutput {
  /// kTrackIntoLeft: matches[i].prev is the previous stereo feature and
  /// curr_left[i] its position in the current left image (matches[i].curr is
  /// left -1; the pipeline fills it). kMatchStereoFeatures: matches only.
  std::vector<TemporalMatch> matches;
  std::vector<Feature2D> curr_left;
  /// kMatchStereoFeatures, optional (empty: none): per match, a sub-pixel
  /// correction (px, |.| <= 16) of the current stereo feature's position that
  /// the tracker measured, e.g. by re-finding the previous feature's patch in
  /// the current image (brief_temporal `refine: patch`). The pipeline adds it
  /// to both current observations of the match (left and right, the disparity
  /// kept) and moves the current point sideways with it, for this motion only.
  std::vector<Eigen::Vector2d> curr_offset;
  /// Optional with curr_offset (empty: none; else one entry per match, px,
  /// |.| <= 16): the right observation's own correction, measured in the
  /// right images (brief_temporal `refine_right`). The pipeline then moves
  /// the right observation by it instead of by curr_offset and triangulates
  /// the current point again from the two corrected observations.
  std::vector<Eigen::Vector2d> curr_right_offset;
  void clear() {
    matches.clear();
    curr_left.clear();
    curr_offset.clear();
    curr_right_offset.clear();
  }
};

/// Establishes correspondences in time. Failure: non-OK for unusable input;
/// losing every feature is an OK, empty result.
class Tracker : public Stage {
 public:
  static constexpr const char* kStageKind = "tracker";

  Status Track(const TrackingInput& input, TrackingOutput* out);
  virtual TrackerMode mode() const = 0;
  /// True when kMatchStereoFeatures needs descriptors on both frames.
  virtual bool NeedsDescriptors() const { return false; }

 private:
  virtual Status DoTrack(const TrackingInput& input, TrackingOutput* out) = 0;
  // Track()'s postcondition on curr_offset / curr_right_offset.
  Status CheckOffsets(const std::vector<Eigen::Vector2d>& offsets, const char* field,
                      std::size_t num_matches) const;
};

}  // namespace vo
