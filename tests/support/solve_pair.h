// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Test helpers shared by the motion-solver tests: run a solver on a
// testing::SyntheticPair, and check that it fails with a reason.
#pragma once

#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "vo/motion_solver.h"
#include "vo/testing/motion_fixtures.h"

namespace vo {
namespace testing {

/// Solves `s` (every pair an inlier) with the optional previous estimate and
/// prior; a non-OK Status is a test failure.
inline MotionEstimate SolveWith(MotionSolver& solver, const SyntheticPair& s,
                                const StereoCamera& cam, const MotionEstimate* initial = nullptr,
                                const MotionPrior* prior = nullptr) {
  MotionProblem p;
  p.prev = &s.prev;
  p.curr = &s.curr;
  p.inlier = &s.inlier;
  p.camera = &cam;
  p.initial = initial;
  p.prior = prior;
  MotionEstimate e;
  EXPECT_TRUE(solver.Solve(p, &e).ok());
  return e;
}

/// Bad input must be an unsuccessful estimate with a reason and an "unknown"
/// covariance, never a Status error or a silent identity; prints the reason
/// after `tag` (the log quotes them).
inline void ExpectFailsWithReason(MotionSolver& solver, const SyntheticPair& s,
                                  const StereoCamera& cam, const std::string& tag,
                                  const std::string& what) {
  const MotionEstimate e = SolveWith(solver, s, cam);
  EXPECT_FALSE(e.success) << tag << " " << what;
  EXPECT_FALSE(e.covariance_valid) << tag << " " << what;
  EXPECT_FALSE(e.failure_reason.empty()) << tag << " " << what;
  std::cout << "[" << tag << "] " << what << " -> " << e.failure_reason << "\n";
}

}  // namespace testing
}  // namespace vo
