// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#pragma once

#include <vector>

#include "vo/camera.h"
#include "vo/frame_state.h"
#include "vo/stage.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {

/// Finds left features in the right image of the same frame and triangulates.
///
/// Input: the frame (pyramids, and right_features when NeedsRightFeatures()),
/// the rectified camera, and the left features to match (a FeatureSet whose
/// descriptors, if any, are row-aligned with its features; this is either the
/// frame's detections or the tracker's output). Output: one StereoFeature per
/// ACCEPTED feature with `left_index` = index into `left.features`, the right
/// observation and its 2x2 covariance, p_cam and its 3x3 covariance Sigma (m^2).
/// Rejected features are simply absent. Failure: non-OK only for unusable input.
class StereoMatcher : public Stage {
 public:
  static constexpr const char* kStageKind = "stereo_matcher";

  Status Match(const FrameState& frame, const StereoCamera& camera,
               const FeatureSet& left, std::vector<StereoFeature>* out);

  /// True when the matcher uses frame.right_features (descriptor matching):
  /// the pipeline then runs the detector on the right image too.
  virtual bool NeedsRightFeatures() const { return false; }
  /// True when the matcher needs descriptors on the left features.
  virtual bool NeedsDescriptors() const { return false; }

 private:
  virtual Status DoMatch(const FrameState& frame, const StereoCamera& camera,
                         const FeatureSet& left,
                         std::vector<StereoFeature>* out) = 0;
};

}  // namespace vo
