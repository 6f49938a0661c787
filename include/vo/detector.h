// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#pragma once

#include <vector>

#include "vo/frame_state.h"
#include "vo/stage.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {

enum class ImageSide { kLeft = 0, kRight = 1 };

/// Finds interest points in one rectified image.
///
/// Input: the image pyramid of one image (level 0: CV_8UC1, full resolution) and
/// the features already retained in that image (tracked from the previous
/// frame). Output: NEW features only, in level-0 pixels, sorted by decreasing
/// score, each at least the implementation's border away from the image edge;
/// optional descriptors (one row per feature) when ProducesDescriptors().
/// Implementations that honour retention skip the image regions the retained
/// features occupy and may return nothing when enough are retained
/// (Doc 6.5 p.9). Detectors may adapt state per side (left/right) from frame to
/// frame (Johansson 3.4.1), hence the non-const call and Reset().
/// Failure: non-OK Status only for unusable input (wrong type, empty image); a
/// textureless image is an OK result with no features.
class Detector : public Stage {
 public:
  static constexpr const char* kStageKind = "detector";

  Status Detect(const std::vector<cv::Mat>& pyramid, ImageSide side,
                const std::vector<Feature2D>& retained, FeatureSet* out);

  /// Both images of one stereo frame: the same outputs, byte for byte, as
  /// Detect(left, kLeft, retained, left_out) followed by
  /// Detect(right, kRight, {}, right_out). An implementation may override
  /// DoDetectStereo() to run the two sides at once on task_runner().
  Status DetectStereo(const std::vector<cv::Mat>& left, const std::vector<cv::Mat>& right,
                      const std::vector<Feature2D>& retained, FeatureSet* left_out,
                      FeatureSet* right_out);

  /// True when Detect() fills FeatureSet::descriptors.
  virtual bool ProducesDescriptors() const { return false; }

 private:
  virtual Status DoDetect(const std::vector<cv::Mat>& pyramid, ImageSide side,
                          const std::vector<Feature2D>& retained,
                          FeatureSet* out) = 0;
  /// Default: DoDetect() on the left, then on the right. Called with both
  /// pyramids checked and both outputs cleared.
  virtual Status DoDetectStereo(const std::vector<cv::Mat>& left,
                                const std::vector<cv::Mat>& right,
                                const std::vector<Feature2D>& retained, FeatureSet* left_out,
                                FeatureSet* right_out);
};

}  // namespace vo
