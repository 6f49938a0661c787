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
  /// covariance / covariance_calibration is the covariance the fit's own
  /// statistics give (what a residual test may subtract as the fit's share of
  /// a residual, e.g. residual_rigidity); not 1 when the solver scaled its
  /// reported covariance by a calibration (ml residual_factor_gain and
  /// residual_factor_floor); > 0.
  double covariance_calibration = 1.0;
  int iterations = 0;
  double cost = 0.0;  ///< final objective (implementation defined)
  int num_inliers = 0;
};

/// What a solver's residuals measure: a capability the solver declares (not
/// read from its options by the pipeline). A multi-head (fusion) pipeline fits
/// the 3-D points of every head in the reference frame, so it accepts only
/// kPoints3d solvers.
enum class ResidualSpace {
  kPoints3d,  ///< differences of 3-D points in the camera frame (Doc 6.5 p.27-29)
  kImage,     ///< reprojections into the reference head's two images, pixels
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
  /// The frame this problem belongs to: the pipeline's count of processed
  /// frames (0, 1, 2, ... since Build() or Reset(); not StereoFrame::index,
  /// which the caller may repeat). Every solve of one frame (the chain, its
  /// refits after rejection, re-tracks) carries the same value; -1 = not
  /// known (a solver used on its own): each call is then its own frame.
  std::int64_t frame_sequence = -1;
  /// True for the solves of a frame after its first (a refit on a narrowed
  /// inlier mask, or a re-track around the fitted motion).
  bool refit = false;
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
  /// Where this solver's residuals live; fixed when the solver is created.
  virtual ResidualSpace residual_space() const = 0;
  /// True when the solver refines problem.initial (when one is given) rather
  /// than solving from scratch (ml, lm_cloud; not the closed-form schonemann).
  /// On a refit after kAfterFit rejection the pipeline then starts the chain
  /// at the first such solver, from the previous fit of the same frame,
  /// instead of re-running the seed solvers before it.
  virtual bool refines_initial() const { return false; }

 private:
  virtual Status DoSolve(const MotionProblem& problem, MotionEstimate* out) = 0;
};

}  // namespace vo
