// vo-test-libs: vo_objects
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The fit loop (src/pipeline/fit_loop.h): a refit after kAfterFit rejection
// starts the chain at the first solver that refines_initial(), seeded by the
// previous fit; a chain without such a solver runs whole every time.
#include "pipeline/fit_loop.h"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace vo {
namespace internal {
namespace {

// Records its calls and the initial estimate it was given; "succeeds" with a
// translation that tells the solvers apart.
class CountingSolver final : public MotionSolver {
 public:
  CountingSolver(std::string name, bool refines, double x) : name_(std::move(name)), refines_(refines), x_(x) {}
  std::string name() const override { return name_; }
  ResidualSpace residual_space() const override { return ResidualSpace::kPoints3d; }
  bool refines_initial() const override { return refines_; }
  void WriteOptions(cv::FileStorage*) const override {}
  int calls = 0;
  std::vector<double> initial_x;  // -1: no initial

 private:
  Status DoSolve(const MotionProblem& p, MotionEstimate* out) override {
    ++calls;
    initial_x.push_back(p.initial != nullptr ? p.initial->T_prev_curr.translation().x() : -1.0);
    out->success = true;
    out->T_prev_curr = Eigen::Isometry3d::Identity();
    out->T_prev_curr.translation().x() = x_ + calls;
    out->covariance_valid = true;
    out->covariance = Matrix6d::Identity();
    out->num_inliers = 0;
    for (std::uint8_t f : *p.inlier) out->num_inliers += f;
    return OkStatus();
  }
  std::string name_;
  bool refines_;
  double x_;
};

// Answers by the number of inliers it is given: translation x (m) and an
// isotropic variance (m^2, rad^2), as a scripted stand-in for a fit whose
// support shrinks.
class ScriptedSolver final : public MotionSolver {
 public:
  explicit ScriptedSolver(std::map<int, std::pair<double, double>> script)
      : script_(std::move(script)) {}
  std::string name() const override { return "scripted"; }
  ResidualSpace residual_space() const override { return ResidualSpace::kPoints3d; }
  bool refines_initial() const override { return true; }
  void WriteOptions(cv::FileStorage*) const override {}

 private:
  Status DoSolve(const MotionProblem& p, MotionEstimate* out) override {
    int n = 0;
    for (std::uint8_t f : *p.inlier) n += f;
    const auto& [x, var] = script_.at(n);
    out->success = true;
    out->T_prev_curr = Eigen::Isometry3d::Identity();
    out->T_prev_curr.translation().x() = x;
    out->covariance_valid = true;
    out->covariance = Matrix6d::Identity() * var;
    out->num_inliers = n;
    return OkStatus();
  }
  std::map<int, std::pair<double, double>> script_;
};

// Removes the first remaining inlier on each of its first `times` calls.
class DropOne final : public OutlierRejector {
 public:
  explicit DropOne(int times) : times_(times) {}
  std::string name() const override { return "drop_one"; }
  RejectorPhase phase() const override { return RejectorPhase::kAfterFit; }
  void WriteOptions(cv::FileStorage*) const override {}

 private:
  Status DoReject(const RejectionInput&, std::vector<std::uint8_t>* inlier) override {
    if (times_-- <= 0) return OkStatus();
    for (auto& f : *inlier) {
      if (f) {
        f = 0;
        break;
      }
    }
    return OkStatus();
  }
  int times_;
};

// Keeps the inliers whose index is below 5 + the fitted translation x (m):
// which points pass depends on the motion they are judged around.
class KeepBelowFitX final : public OutlierRejector {
 public:
  std::string name() const override { return "keep_below_fit_x"; }
  RejectorPhase phase() const override { return RejectorPhase::kAfterFit; }
  void WriteOptions(cv::FileStorage*) const override {}

 private:
  Status DoReject(const RejectionInput& in, std::vector<std::uint8_t>* inlier) override {
    const double limit = 5.0 + in.motion->T_prev_curr.translation().x();
    for (std::size_t i = 0; i < inlier->size(); ++i) {
      if (static_cast<double>(i) >= limit) (*inlier)[i] = 0;
    }
    return OkStatus();
  }
};

struct Fixture {
  std::vector<StereoFeature> P = std::vector<StereoFeature>(10), Q = std::vector<StereoFeature>(10);
  std::vector<std::uint8_t> inlier = std::vector<std::uint8_t>(10, 1);
  StereoCamera camera;
  MotionPrior prior;
  int solves = 0;
  FitProblem Problem() {
    FitProblem fp;
    fp.P = &P;
    fp.Q = &Q;
    fp.inlier = &inlier;
    fp.camera = &camera;
    fp.prior = &prior;
    fp.solves = &solves;
    return fp;
  }
};

TEST(FitLoop, ARefitStartsAtTheRefiningSolverFromThePreviousFit) {
  Fixture f;
  std::vector<std::unique_ptr<MotionSolver>> solvers;
  solvers.emplace_back(new CountingSolver("seed", false, 100.0));
  solvers.emplace_back(new CountingSolver("refine", true, 200.0));
  std::vector<std::unique_ptr<OutlierRejector>> rejectors;
  rejectors.emplace_back(new DropOne(2));
  MotionEstimate e;
  std::vector<StageSummary> summaries;
  ASSERT_TRUE(
      FitWithRefits(solvers, rejectors, FitLoopOptions(), f.Problem(), &e, &summaries).ok());
  auto& seed = static_cast<CountingSolver&>(*solvers[0]);
  auto& refine = static_cast<CountingSolver&>(*solvers[1]);
  // First fit: seed then refine; two refits (two rejections): refine alone.
  EXPECT_EQ(seed.calls, 1);
  ASSERT_EQ(refine.calls, 3);
  EXPECT_EQ(refine.initial_x[0], 101.0);  // the seed's estimate
  EXPECT_EQ(refine.initial_x[1], 201.0);  // its own first fit
  EXPECT_EQ(refine.initial_x[2], 202.0);  // its own second fit
  EXPECT_EQ(e.T_prev_curr.translation().x(), 203.0);
  EXPECT_EQ(e.num_inliers, 8);
  EXPECT_EQ(f.solves, 3);
}

TEST(FitLoop, AChainWithoutARefiningSolverRunsWholeOnEveryRefit) {
  Fixture f;
  std::vector<std::unique_ptr<MotionSolver>> solvers;
  solvers.emplace_back(new CountingSolver("closed_form", false, 0.0));
  std::vector<std::unique_ptr<OutlierRejector>> rejectors;
  rejectors.emplace_back(new DropOne(1));
  MotionEstimate e;
  std::vector<StageSummary> summaries;
  ASSERT_TRUE(
      FitWithRefits(solvers, rejectors, FitLoopOptions(), f.Problem(), &e, &summaries).ok());
  auto& s = static_cast<CountingSolver&>(*solvers[0]);
  ASSERT_EQ(s.calls, 2);
  EXPECT_EQ(s.initial_x[0], -1.0);
  EXPECT_EQ(s.initial_x[1], -1.0);  // no warm start for a solver that does not refine
}

// The refit guard (FitLoopOptions::refit_guard): a refit that loses most of
// the information (covariance determinant up by more than exp(guard)) and
// leaves the earlier fit's 95 % region is undone; either alone is a normal
// refit. 10 inliers, three rejections of one point each.
struct GuardRun {
  MotionEstimate e;
  std::vector<std::uint8_t> inlier;
  std::string message;
};

GuardRun RunGuarded(std::map<int, std::pair<double, double>> script, double guard) {
  Fixture f;
  std::vector<std::unique_ptr<MotionSolver>> solvers;
  solvers.emplace_back(new ScriptedSolver(std::move(script)));
  std::vector<std::unique_ptr<OutlierRejector>> rejectors;
  rejectors.emplace_back(new DropOne(3));
  FitLoopOptions o;
  o.max_refits = 3;
  o.refit_guard = guard;
  GuardRun r;
  std::vector<StageSummary> summaries;
  EXPECT_TRUE(FitWithRefits(solvers, rejectors, o, f.Problem(), &r.e, &summaries).ok());
  r.inlier = f.inlier;
  if (!summaries.empty()) r.message = summaries.back().message;
  return r;
}

int Count(const std::vector<std::uint8_t>& v) {
  int n = 0;
  for (std::uint8_t f : v) n += f;
  return n;
}

TEST(FitLoop, TheRefitGuardUndoesARunaway) {
  // 10 -> 9 points: the variance x100 (log det +27.6) and the motion 1 m =
  // 10 sigma away: undone, the 10-point fit and its inliers stay.
  const std::map<int, std::pair<double, double>> runaway = {
      {10, {0.0, 0.01}}, {9, {1.0, 1.0}}, {8, {2.0, 4.0}}, {7, {4.0, 16.0}}};
  const GuardRun off = RunGuarded(runaway, 0.0);
  EXPECT_EQ(off.e.T_prev_curr.translation().x(), 4.0);
  EXPECT_EQ(Count(off.inlier), 7);
  const GuardRun on = RunGuarded(runaway, 5.0);
  EXPECT_EQ(on.e.T_prev_curr.translation().x(), 0.0);
  EXPECT_EQ(on.e.num_inliers, 10);
  EXPECT_EQ(Count(on.inlier), 10);
  EXPECT_NE(on.message.find("refit undone"), std::string::npos) << on.message;
}

TEST(FitLoop, TheRefitGuardKeepsNormalRefits) {
  // The variance grows as much but the motion stays inside the region.
  const GuardRun still = RunGuarded({{10, {0.0, 0.01}}, {9, {0.01, 1.0}}, {8, {0.02, 1.0}},
                                     {7, {0.03, 1.0}}}, 5.0);
  EXPECT_EQ(Count(still.inlier), 7);
  EXPECT_EQ(still.e.T_prev_curr.translation().x(), 0.03);
  // The motion moves 10 sigma but the variance shrinks (outliers removed).
  const GuardRun better = RunGuarded({{10, {0.0, 0.01}}, {9, {1.0, 0.005}}, {8, {1.1, 0.004}},
                                      {7, {1.2, 0.003}}}, 5.0);
  EXPECT_EQ(Count(better.inlier), 7);
  EXPECT_EQ(better.e.T_prev_curr.translation().x(), 1.2);
  // Growth just under the guard: 6 ln(2.2) = 4.73 < 5.
  const GuardRun under = RunGuarded({{10, {0.0, 0.01}}, {9, {1.0, 0.022}}, {8, {1.0, 0.022}},
                                     {7, {1.0, 0.022}}}, 5.0);
  EXPECT_EQ(Count(under.inlier), 7);
}

// FitLoopOptions::rejudge: the first fit (10 points, x 0) keeps points 0-4;
// their refit moves to x 3, around which points 0-7 pass. The seeds' loop
// only judges the survivors again and stops at 5; re-judging brings 5-7 back
// and stops when a round keeps the set it started from (8 points).
TEST(FitLoop, RejudgingLetsAPointRemovedAroundTheFirstFitReturn) {
  for (const bool rejudge : {false, true}) {
    Fixture f;
    std::vector<std::unique_ptr<MotionSolver>> solvers;
    solvers.emplace_back(new ScriptedSolver({{10, {0.0, 0.01}}, {5, {3.0, 0.02}}, {8, {3.0, 0.01}}}));
    std::vector<std::unique_ptr<OutlierRejector>> rejectors;
    rejectors.emplace_back(new KeepBelowFitX());
    FitLoopOptions o;
    o.max_refits = 8;
    o.rejudge = rejudge;
    MotionEstimate e;
    std::vector<StageSummary> summaries;
    ASSERT_TRUE(FitWithRefits(solvers, rejectors, o, f.Problem(), &e, &summaries).ok());
    EXPECT_EQ(Count(f.inlier), rejudge ? 8 : 5) << rejudge;
    EXPECT_EQ(e.num_inliers, rejudge ? 8 : 5) << rejudge;
    for (int i = 0; i < 10; ++i) EXPECT_EQ(f.inlier[i], i < (rejudge ? 8 : 5) ? 1 : 0) << i;
  }
}

}  // namespace
}  // namespace internal
}  // namespace vo
