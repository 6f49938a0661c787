// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The fit (Doc 6.5 steps 5-6 and 8): the motion-solver chain, each solver
// started from the previous one's answer, then the kAfterFit rejectors
// (rigidity test #2, p.30), each change followed by a refit, up to
// max_refits times; optionally a guard against a runaway of that loop (not in
// the seeds, FitLoopOptions::refit_guard).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vo/camera.h"
#include "vo/motion_solver.h"
#include "vo/outlier_rejector.h"
#include "vo/types.h"

namespace vo {
namespace internal {

struct FitProblem {
  const std::vector<StereoFeature>* P = nullptr;
  const std::vector<StereoFeature>* Q = nullptr;
  std::vector<std::uint8_t>* inlier = nullptr;  ///< updated by the kAfterFit rejectors
  const StereoCamera* camera = nullptr;
  const MotionPrior* prior = nullptr;
  std::int64_t frame_sequence = -1;  ///< MotionProblem::frame_sequence
  int* solves = nullptr;  ///< chain solves of this frame so far (refit flag), counted up; may be null
};

/// Runs the chain once, each solver seeded by the one before; a non-OK Status
/// carries the failure reason ("motion_solver <name>: <why>"), an error of the
/// solver or a non-finite answer. With a successful `warm_start` (the frame's
/// previous fit, on a refit) the chain starts at the first solver that
/// refines_initial(), seeded by it; without such a solver, or without
/// warm_start, it runs whole.
Status SolveChain(const std::vector<std::unique_ptr<MotionSolver>>& solvers,
                  const FitProblem& problem, MotionEstimate* estimate,
                  std::vector<StageSummary>* summaries,
                  const MotionEstimate* warm_start = nullptr);

struct FitLoopOptions {
  int max_refits = 3;  ///< PipelineOptions::max_refits
  /// PipelineOptions::refit_guard: a refit whose covariance determinant grew
  /// by more than exp(refit_guard) over the fit before that rejection, and
  /// whose motion left that fit's 95 % region (chi^2_6 12.59), is undone: the
  /// earlier fit and its inliers stay, and the loop ends. 0: off.
  double refit_guard = 0.0;
  /// PipelineOptions::refit_rejudge: each round's kAfterFit rejectors start
  /// again from the inliers the fit started with (not from the last round's
  /// survivors); the loop ends when a round keeps the same set as the one
  /// before it, or after max_refits rounds.
  bool rejudge = false;
};

/// Solve, then reject on residuals and refit while the inliers change.
Status FitWithRefits(const std::vector<std::unique_ptr<MotionSolver>>& solvers,
                     const std::vector<std::unique_ptr<OutlierRejector>>& rejectors,
                     const FitLoopOptions& options, const FitProblem& problem,
                     MotionEstimate* estimate, std::vector<StageSummary>* summaries);

}  // namespace internal
}  // namespace vo
