// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vo/camera.h"
#include "vo/stage.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {

/// A solver's answer. Conventions as in types.h.
struct MotionEstimate {
  bool success = false;
  std::string failure_reason;  ///< why not, when !success
  Eigen::Isometry3d T_prev_curr = Eigen::Isometry3d::Identity();
  Matrix6d covariance = Matrix6d::Identity();
  bool covariance_valid = false;  ///< false: covariance unknown
  int iterations = 0;
  double cost = 0.0;  ///< final objective (implementation defined)
  int num_inliers = 0;
};

struct MotionProblem {
  /// Parallel arrays as in RejectionInput; only entries with inlier[i] != 0 count.
  const std::vector<StereoFeature>* prev = nullptr;
  const std::vector<StereoFeature>* curr = nullptr;
  const std::vector<std::uint8_t>* inlier = nullptr;
  const StereoCamera* camera = nullptr;
  /// Result of the previous solver in the chain (e.g. Schonemann before ML),
  /// or null for the first solver.
  const MotionEstimate* initial = nullptr;
  /// External prior of this frame (may be invalid).
  const MotionPrior* prior = nullptr;
};

/// Estimates T_prev_curr from 3-D/2-D correspondences. Solvers form a chain
/// in the pipeline; each receives the previous one's estimate as `initial`.
/// Too few or degenerate points, divergence, non-finite input → an estimate
/// with success = false and a reason (never a silent identity); non-OK Status
/// only for inconsistent input sizes.
class MotionSolver : public Stage {
 public:
  static constexpr const char* kStageKind = "motion_solver";

  Status Solve(const MotionProblem& problem, MotionEstimate* out);

 private:
  virtual Status DoSolve(const MotionProblem& problem, MotionEstimate* out) = 0;
};

}  // namespace vo
