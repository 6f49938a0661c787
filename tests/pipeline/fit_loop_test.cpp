// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The fit loop (src/pipeline/fit_loop.h): a refit after kAfterFit rejection
// starts the chain at the first solver that refines_initial(), seeded by the
// previous fit; a chain without such a solver runs whole every time.
#include "pipeline/fit_loop.h"

#include <gtest/gtest.h>

#include <string>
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
  ASSERT_TRUE(FitWithRefits(solvers, rejectors, 3, f.Problem(), &e, &summaries).ok());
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
  ASSERT_TRUE(FitWithRefits(solvers, rejectors, 3, f.Problem(), &e, &summaries).ok());
  auto& s = static_cast<CountingSolver&>(*solvers[0]);
  ASSERT_EQ(s.calls, 2);
  EXPECT_EQ(s.initial_x[0], -1.0);
  EXPECT_EQ(s.initial_x[1], -1.0);  // no warm start for a solver that does not refine
}

}  // namespace
}  // namespace internal
}  // namespace vo
