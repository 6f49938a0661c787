// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "pipeline/fit_loop.h"

#include <algorithm>

#include "pipeline/stage_call.h"

namespace vo {
namespace internal {
namespace {

int CountInliers(const std::vector<std::uint8_t>& inlier) {
  return static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
}

}  // namespace

Status SolveChain(const std::vector<std::unique_ptr<MotionSolver>>& solvers,
                  const FitProblem& problem, MotionEstimate* estimate,
                  std::vector<StageSummary>* summaries, const MotionEstimate* warm_start) {
  MotionEstimate previous;
  bool have_previous = false;
  const bool refit = problem.solves != nullptr && (*problem.solves)++ > 0;
  std::size_t first = 0;
  if (warm_start != nullptr && warm_start->success) {
    for (std::size_t k = 0; k < solvers.size(); ++k) {
      if (solvers[k]->refines_initial()) {
        first = k;
        previous = *warm_start;
        have_previous = true;
        break;
      }
    }
  }
  for (std::size_t k = first; k < solvers.size(); ++k) {
    const auto& solver = solvers[k];
    MotionProblem mp;
    mp.prev = problem.P;
    mp.curr = problem.Q;
    mp.inlier = problem.inlier;
    mp.camera = problem.camera;
    mp.initial = have_previous ? &previous : nullptr;
    mp.prior = problem.prior;
    mp.frame_sequence = problem.frame_sequence;
    mp.refit = refit;
    MotionEstimate next;
    VO_RETURN_IF_ERROR(CallStage(
        *solver, MotionSolver::kStageKind, "", CountInliers(*problem.inlier), summaries,
        [&] { return solver->Solve(mp, &next); }, [&] { return next.num_inliers; }));
    const std::string who = std::string(MotionSolver::kStageKind) + " " + solver->name() + ": ";
    if (!next.success) {
      summaries->back().message = next.failure_reason;
      return FailedPreconditionError(who + next.failure_reason);
    }
    if (!next.T_prev_curr.matrix().allFinite()) {
      return FailedPreconditionError(who + "non-finite motion");
    }
    previous = next;
    have_previous = true;
  }
  *estimate = previous;
  return OkStatus();
}

Status FitWithRefits(const std::vector<std::unique_ptr<MotionSolver>>& solvers,
                     const std::vector<std::unique_ptr<OutlierRejector>>& rejectors,
                     int max_refits, const FitProblem& problem, MotionEstimate* estimate,
                     std::vector<StageSummary>* summaries) {
  VO_RETURN_IF_ERROR(SolveChain(solvers, problem, estimate, summaries));
  // Step 8 (rigidity #2, Doc 6.5 p.30): reject on residuals, then refit.
  std::vector<std::uint8_t>& inlier = *problem.inlier;
  for (int refit = 0; refit < max_refits; ++refit) {
    bool changed = false;
    RejectionInput rin;
    rin.prev = problem.P;
    rin.curr = problem.Q;
    rin.camera = problem.camera;
    rin.motion = estimate;
    for (const auto& r : rejectors) {
      if (r->phase() != RejectorPhase::kAfterFit) continue;
      const int before = CountInliers(inlier);
      VO_RETURN_IF_ERROR(CallStage(
          *r, OutlierRejector::kStageKind, "", before, summaries,
          [&] { return r->Reject(rin, &inlier); }, [&] { return CountInliers(inlier); }));
      changed = changed || CountInliers(inlier) != before;
    }
    if (!changed) break;
    const MotionEstimate last = *estimate;
    VO_RETURN_IF_ERROR(SolveChain(solvers, problem, estimate, summaries, &last));
  }
  return OkStatus();
}

}  // namespace internal
}  // namespace vo
