// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#pragma once

#include <cstdint>
#include <vector>

#include "vo/camera.h"
#include "vo/stage.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {

struct MotionEstimate;

/// When the pipeline runs a rejector.
enum class RejectorPhase {
  kBeforeFit,  ///< on 2-D/3-D consistency alone (RANSAC-F, rigidity test #1)
  kAfterFit,   ///< on residuals of the fitted motion; the pipeline refits after
};

struct RejectionInput {
  /// Parallel arrays: prev[i] (previous frame) corresponds to curr[i].
  const std::vector<StereoFeature>* prev = nullptr;
  const std::vector<StereoFeature>* curr = nullptr;
  const StereoCamera* camera = nullptr;
  /// The fitted motion (kAfterFit only; null before the fit).
  const MotionEstimate* motion = nullptr;
};

/// Marks outliers among temporal correspondences. `inlier` has one entry per
/// correspondence on input (1 = still in); the rejector may only clear
/// entries. Deterministic: any randomness is seeded from the options.
/// Failure: non-OK for inconsistent input sizes.
class OutlierRejector : public Stage {
 public:
  static constexpr const char* kStageKind = "outlier_rejector";

  Status Reject(const RejectionInput& input, std::vector<std::uint8_t>* inlier);
  virtual RejectorPhase phase() const = 0;

 private:
  virtual Status DoReject(const RejectionInput& input,
                          std::vector<std::uint8_t>* inlier) = 0;
};

}  // namespace vo
