// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "pipeline/fit_loop.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Cholesky>

#include "vo/geometry/so3.h"

#include "pipeline/stage_call.h"

namespace vo {
namespace internal {
namespace {

int CountInliers(const std::vector<std::uint8_t>& inlier) {
  return static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
}

// log det of a covariance from its Cholesky factor.
double LogDet(const Eigen::LLT<Matrix6d>& llt) {
  double s = 0.0;
  for (int i = 0; i < 6; ++i) s += std::log(llt.matrixL()(i, i));
  return 2.0 * s;
}

constexpr double kRefitShiftChi2 = 12.59;  // chi^2_6 at 0.95

// The refit guard (FitLoopOptions::refit_guard; not in the seeds). A post-fit
// rejection should remove points that disagree with a good fit; when the fit
// was pulled off by them, the 2-sigma test removes the points that pinned the
// motion instead, the refit moves further along the weak direction, and the
// loop runs away (best, town_nuisance seed 3 at supersample 2, frame 138:
// 164 -> 104 -> 81 -> 60 inliers, lateral 6 -> 32 -> 75 -> 158 mm, the
// covariance determinant x1100 on the first refit, 118 % of a 132 mm step).
// True when the refit is to be undone, with the stage summary's message.
bool RefitRanAway(const MotionEstimate& before, const MotionEstimate& after, double guard,
                  std::string* why) {
  if (!(guard > 0.0) || !before.covariance_valid || !after.covariance_valid) return false;
  // Each covariance factored once: its log det, and (before's) the shift's chi^2.
  const Eigen::LLT<Matrix6d> llt_before(before.covariance), llt_after(after.covariance);
  if (llt_before.info() != Eigen::Success || llt_after.info() != Eigen::Success) return false;
  const double growth = LogDet(llt_after) - LogDet(llt_before);
  if (!(growth > guard)) return false;  // also false for a non-finite growth
  const Vector6d d = RightPerturbationError(before.T_prev_curr, after.T_prev_curr);
  const double shift = d.dot(llt_before.solve(d));
  if (!(shift > kRefitShiftChi2)) return false;
  char buf[160];
  std::snprintf(buf, sizeof(buf),
                "refit undone: covariance log det +%.2f, shift chi2 %.1f from the fit before it",
                growth, shift);
  *why = buf;
  return true;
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
                     const FitLoopOptions& options, const FitProblem& problem,
                     MotionEstimate* estimate, std::vector<StageSummary>* summaries) {
  VO_RETURN_IF_ERROR(SolveChain(solvers, problem, estimate, summaries));
  // Step 8 (rigidity #2, Doc 6.5 p.30): reject on residuals, then refit.
  std::vector<std::uint8_t>& inlier = *problem.inlier;
  std::vector<std::uint8_t> before_rejection;
  // FitLoopOptions::rejudge: every round judges the matches the fit started
  // from, so a match removed around an early fit can come back.
  const std::vector<std::uint8_t> candidates =
      options.rejudge ? inlier : std::vector<std::uint8_t>();
  for (int refit = 0; refit < options.max_refits; ++refit) {
    bool changed = false;
    if (options.refit_guard > 0.0 || options.rejudge) before_rejection = inlier;
    if (options.rejudge) inlier = candidates;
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
    if (options.rejudge) changed = inlier != before_rejection;
    if (!changed) break;
    const MotionEstimate last = *estimate;
    VO_RETURN_IF_ERROR(SolveChain(solvers, problem, estimate, summaries, &last));
    std::string why;
    if (RefitRanAway(last, *estimate, options.refit_guard, &why)) {
      *estimate = last;
      inlier = before_rejection;
      if (!summaries->empty()) summaries->back().message = why;
      break;
    }
  }
  return OkStatus();
}

}  // namespace internal
}  // namespace vo
