// vo-test-libs: vo_core vo_geometry_so3 vo_motion_solver_schonemann vo_motion_solver_ml
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/motion_solver/ml.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <string>

#include "vo/geometry/so3.h"
#include "vo/motion_solver/schonemann.h"

#include "motion_solver/motion3d.h"
#include "support/offset_pair.h"
#include "support/solve_pair.h"
#include "vo/testing/motion_fixtures.h"

namespace vo {
namespace {

using testing::NoiseModel;
using testing::PixelNoise;

using testing::SolveWith;

TEST(Ml, ConversionToRightPerturbationMatchesFiniteDifferences) {
  std::mt19937 rng(10);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Isometry3d T_cp = testing::RandomMotion(0.5, 3.0, &rng);
    const Matrix6d A = motion3d::MatthiesToRightPerturbation(T_cp.translation());
    for (int k = 0; k < 6; ++k) {
      const double h = 1e-6;
      Vector6d p = Vector6d::Zero();
      p(k) = h;
      Eigen::Isometry3d T_true = Eigen::Isometry3d::Identity();
      T_true.linear() = ExpSO3(p.head<3>()) * T_cp.linear();
      T_true.translation() = T_cp.translation() + p.tail<3>();
      const Vector6d d = RightPerturbationError(T_cp.inverse(), T_true.inverse());
      EXPECT_LT((d / h - A.col(k)).norm(), 1e-5) << "column " << k;
    }
  }
  // Statistical check: samples of Matthies' perturbation with covariance S map
  // to right perturbations with covariance A S A^T.
  Eigen::Isometry3d T_cp = testing::RandomMotion(0.3, 2.0, &rng);
  Matrix6d L = Matrix6d::Zero();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j <= i; ++j) L(i, j) = (i == j ? 1.0 : 0.3) * 1e-3;
  const Matrix6d S = L * L.transpose();
  Matrix6d emp = Matrix6d::Zero();
  const int n = 20000;
  for (int s = 0; s < n; ++s) {
    Vector6d z;
    for (int k = 0; k < 6; ++k) z(k) = g(rng);
    const Vector6d p = L * z;
    Eigen::Isometry3d T_true = Eigen::Isometry3d::Identity();
    T_true.linear() = ExpSO3(p.head<3>()) * T_cp.linear();
    T_true.translation() = T_cp.translation() + p.tail<3>();
    const Vector6d d = RightPerturbationError(T_cp.inverse(), T_true.inverse());
    emp += d * d.transpose();
  }
  emp /= n;
  Matrix6d expect;
  ASSERT_TRUE(motion3d::MatthiesCovarianceToRight(S.inverse(), T_cp.translation(), &expect));
  EXPECT_LT((emp - expect).norm() / expect.norm(), 0.05);
}

TEST(Ml, RecoversExactMotionBothResiduals) {
  const StereoCamera cam = testing::KittiLikeCamera();
  std::mt19937 rng(11);
  for (const char* r : {"3d", "reprojection"}) {
    MlOptions o;
    o.residual = r;
    auto solver = MakeMlSolver(o);
    ASSERT_TRUE(solver.ok());
    EXPECT_EQ((*solver)->name(), "ml");
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Isometry3d T = testing::RandomMotion(0.2, 2.0, &rng);
      auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 50, 3, 30, &rng),
                                 NoiseModel(), &rng);
      // From an identity initial estimate (far from the truth) ...
      MotionEstimate init;
      init.success = true;
      MotionEstimate e = SolveWith(**solver, s, cam, &init);
      ASSERT_TRUE(e.success) << r << ": " << e.failure_reason;
      EXPECT_LE(RightPerturbationError(e.T_prev_curr, T).norm(), 1e-9) << r;
      EXPECT_TRUE(e.covariance_valid);
      // ... and from its own Schonemann fit.
      e = SolveWith(**solver, s, cam);
      ASSERT_TRUE(e.success) << e.failure_reason;
      EXPECT_LE(RightPerturbationError(e.T_prev_curr, T).norm(), 1e-9) << r;
    }
  }
}

TEST(Ml, NotConvergedWithinMaxIterationsFails) {
  const StereoCamera cam = testing::KittiLikeCamera();
  std::mt19937 rng(12);
  MlOptions o;
  o.max_iterations = 1;
  auto solver = MakeMlSolver(o);
  const Eigen::Isometry3d T = testing::RandomMotion(0.2, 2.0, &rng);
  auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 50, 3, 30, &rng),
                             NoiseModel{PixelNoise::kGaussian, 0.5}, &rng);
  MotionEstimate init;
  init.success = true;  // identity: needs several iterations
  MotionEstimate e = SolveWith(**solver, s, cam, &init);
  EXPECT_FALSE(e.success);
  EXPECT_FALSE(e.covariance_valid);
  EXPECT_NE(e.failure_reason.find("not converged"), std::string::npos) << e.failure_reason;
}

TEST(Ml, BadInputFailsWithReason) {
  const StereoCamera cam = testing::KittiLikeCamera();
  std::mt19937 rng(13);
  for (const char* r : {"3d", "reprojection"}) {
    MlOptions o;
    o.residual = r;
    auto solver = MakeMlSolver(o);
    const Eigen::Isometry3d T = testing::RandomMotion(0.05, 1.0, &rng);
    auto check_fails = [&](const testing::SyntheticPair& s, const std::string& what) {
      testing::ExpectFailsWithReason(**solver, s, cam, std::string("ml ") + r, what);
    };
    for (const auto& c : testing::DegenerateMotionCases(cam, T, &rng)) check_fails(c.second, c.first);
    auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 20, 5, 10, &rng),
                               NoiseModel(), &rng);
    s.prev[3].covariance(0, 0) = std::numeric_limits<double>::quiet_NaN();
    check_fails(s, "NaN covariance");
  }
}

// Mean NEES over many frames of the KITTI-like synthetic fixture (0.5 px
// Gaussian pixel noise, points 3-30 m). Band: chi-square with 6N dof over N.
double MeanNees(MotionSolver& solver, int frames, std::mt19937* rng, double* mean_rot_err) {
  const StereoCamera cam = testing::KittiLikeCamera();
  double nees = 0;
  *mean_rot_err = 0;
  for (int f = 0; f < frames; ++f) {
    const Eigen::Isometry3d T = testing::RandomMotion(0.1, 1.5, rng);
    auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 100, 3, 30, rng),
                               NoiseModel{PixelNoise::kGaussian, 0.5}, rng);
    MotionEstimate e = SolveWith(solver, s, cam);
    EXPECT_TRUE(e.success) << e.failure_reason;
    if (!e.success) return -1;
    const Vector6d d = RightPerturbationError(e.T_prev_curr, T);
    nees += d.dot(e.covariance.ldlt().solve(d));
    *mean_rot_err += d.head<3>().norm();
  }
  *mean_rot_err /= frames;
  return nees / frames;
}

TEST(Ml, CovarianceIsHonestNees) {
  const int frames = 300;
  const double lo = testing::ChiSquareQuantile(6.0 * frames, -1.959964) / frames;
  const double hi = testing::ChiSquareQuantile(6.0 * frames, 1.959964) / frames;
  for (const char* r : {"3d", "reprojection"}) {
    MlOptions o;
    o.residual = r;
    auto solver = MakeMlSolver(o);
    std::mt19937 rng(14);
    double rot = 0;
    const double nees = MeanNees(**solver, frames, &rng, &rot);
    std::cout << "[ml] residual=" << r << " mean NEES over " << frames << " frames = " << nees
              << " (95% band [" << lo << ", " << hi << "]), mean rotation error " << rot
              << " rad\n";
    RecordProperty(std::string("mean_nees_") + r, std::to_string(nees));
    EXPECT_GT(nees, lo) << r;
    EXPECT_LT(nees, hi) << r;
  }
}

// Rescales a pair's input covariances to claim 0.5 px whatever the true
// pixel noise `true_sigma` was.
template <class Pair>
void ClaimHalfPixel(double true_sigma, Pair* s) {
  const double k = 0.25 / (true_sigma * true_sigma);
  for (auto* v : {&s->prev, &s->curr}) {
    for (StereoFeature& sf : *v) {
      sf.covariance *= k;
      sf.left.covariance *= k;
      sf.right.covariance *= k;
    }
  }
}

// covariance_scaling "residual": when every input covariance understates the
// pixel noise 4x in variance (1 px noise, 0.5 px claimed), "none" reports a
// 4x too small Sigma_M (NEES ~24) and the a posteriori variance factor brings
// it back to ~6; with honest inputs the factor (floored at 1) changes little.
TEST(Ml, ResidualCovarianceScalingRepairsUnderstatedInputs) {
  const StereoCamera cam = testing::KittiLikeCamera();
  for (const char* r : {"3d", "reprojection"}) {
    for (const char* scaling : {"none", "residual"}) {
      for (double true_sigma : {0.5, 1.0}) {
        MlOptions o;
        o.residual = r;
        o.covariance_scaling = scaling;
        auto solver = MakeMlSolver(o);
        ASSERT_TRUE(solver.ok());
        std::mt19937 rng(21);
        const int frames = 150;
        double nees = 0;
        for (int f = 0; f < frames; ++f) {
          const Eigen::Isometry3d T = testing::RandomMotion(0.1, 1.5, &rng);
          auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 100, 3, 30, &rng),
                                     NoiseModel{PixelNoise::kGaussian, true_sigma}, &rng);
          ClaimHalfPixel(true_sigma, &s);
          MotionEstimate e = SolveWith(**solver, s, cam);
          ASSERT_TRUE(e.success) << e.failure_reason;
          const Vector6d d = RightPerturbationError(e.T_prev_curr, T);
          nees += d.dot(e.covariance.ldlt().solve(d));
        }
        nees /= frames;
        std::cout << "[ml] residual=" << r << " covariance_scaling=" << scaling
                  << " true noise " << true_sigma << " px (0.5 claimed): mean NEES " << nees
                  << "\n";
        const bool understated = true_sigma > 0.5;
        if (std::string(scaling) == "residual" || !understated) {
          EXPECT_GT(nees, 4.5) << r << " " << scaling << " " << true_sigma;
          EXPECT_LT(nees, 8.0) << r << " " << scaling << " " << true_sigma;
        } else {
          EXPECT_GT(nees, 18.0) << r;
        }
      }
    }
  }
}

// residual_factor_gain (session 16): the motion is the gain-1 motion, the
// reported covariance is the gain-1 one times covariance_calibration, and that
// is max(1, g c) / max(1, c) for the fit's a posteriori factor c (here, 1 px
// noise claimed as 0.5 px: c ~ 4, and honest inputs: c ~ 1).
TEST(Ml, ResidualFactorGainScalesOnlyTheReportedCovariance) {
  const StereoCamera cam = testing::KittiLikeCamera();
  for (double true_sigma : {0.5, 1.0}) {
    MlOptions o1;
    o1.residual = "reprojection";
    o1.covariance_scaling = "residual";
    MlOptions o2 = o1;
    o2.residual_factor_gain = 2.5;
    auto s1 = MakeMlSolver(o1);
    auto s2 = MakeMlSolver(o2);
    ASSERT_TRUE(s1.ok() && s2.ok());
    std::mt19937 rng(5);
    int inflated = 0;
    for (int f = 0; f < 20; ++f) {
      const Eigen::Isometry3d T = testing::RandomMotion(0.1, 1.5, &rng);
      auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 100, 3, 30, &rng),
                                 NoiseModel{PixelNoise::kGaussian, true_sigma}, &rng);
      ClaimHalfPixel(true_sigma, &s);
      const MotionEstimate a = SolveWith(**s1, s, cam);
      const MotionEstimate b = SolveWith(**s2, s, cam);
      ASSERT_TRUE(a.success && b.success);
      EXPECT_EQ(a.covariance_calibration, 1.0);
      EXPECT_TRUE(a.T_prev_curr.matrix() == b.T_prev_curr.matrix()) << "frame " << f;
      ASSERT_GE(b.covariance_calibration, 1.0);
      EXPECT_LE(b.covariance_calibration, 2.5 + 1e-12);
      EXPECT_LT((b.covariance - b.covariance_calibration * a.covariance).norm(),
                1e-12 * b.covariance.norm());
      // Understated inputs (c ~ 4 > 1): the whole gain shows.
      if (true_sigma > 0.5) {
        EXPECT_NEAR(b.covariance_calibration, 2.5, 1e-12) << "frame " << f;
      }
      inflated += b.covariance_calibration > 1.0;
    }
    // Honest inputs (c ~ 1, below 1 in about half the frames): mostly inflated too.
    EXPECT_GE(inflated, 15) << "true noise " << true_sigma;
  }
}

// residual_factor_floor (session 21): with overstated inputs (0.25 px noise
// claimed as 0.5 px, a posteriori factor c ~ 0.25) the reported factor is
// max(floor, g c) instead of max(1, g c): below 1, the motion unchanged, and
// residual_rigidity's share of the fit (covariance / calibration) the same.
TEST(Ml, ResidualFactorFloorLowersOnlyTheReportedCovariance) {
  const StereoCamera cam = testing::KittiLikeCamera();
  MlOptions o1;
  o1.residual = "reprojection";
  o1.covariance_scaling = "residual";
  o1.residual_factor_gain = 2.5;
  MlOptions o2 = o1;
  o2.residual_factor_floor = 0.4;
  auto s1 = MakeMlSolver(o1);
  auto s2 = MakeMlSolver(o2);
  ASSERT_TRUE(s1.ok() && s2.ok());
  MlOptions bad = o1;
  bad.residual_factor_floor = 0.0;
  EXPECT_FALSE(MakeMlSolver(bad).ok());
  bad.residual_factor_floor = 1.5;
  EXPECT_FALSE(MakeMlSolver(bad).ok());
  std::mt19937 rng(11);
  int lowered = 0;
  for (int f = 0; f < 20; ++f) {
    const Eigen::Isometry3d T = testing::RandomMotion(0.1, 1.5, &rng);
    auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 100, 3, 30, &rng),
                               NoiseModel{PixelNoise::kGaussian, 0.25}, &rng);
    ClaimHalfPixel(0.25, &s);  // variance overstated 4x
    const MotionEstimate a = SolveWith(**s1, s, cam);
    const MotionEstimate b = SolveWith(**s2, s, cam);
    ASSERT_TRUE(a.success && b.success);
    EXPECT_TRUE(a.T_prev_curr.matrix() == b.T_prev_curr.matrix()) << "frame " << f;
    EXPECT_GE(a.covariance_calibration, 1.0);
    EXPECT_GE(b.covariance_calibration, 0.4 - 1e-12);
    EXPECT_LE(b.covariance_calibration, a.covariance_calibration);
    // The same fit covariance behind both reports.
    EXPECT_LT((b.covariance / b.covariance_calibration - a.covariance / a.covariance_calibration).norm(),
              1e-12 * a.covariance.norm());
    lowered += b.covariance_calibration < 1.0;
  }
  EXPECT_GE(lowered, 15);  // 2.5 c ~ 0.6 < 1 in most frames
}

// estimate_disparity_offset: a constant offset delta of every measured right
// column (measured disparity = true - delta, re-triangulated as a pipeline
// would) is recovered over a sequence, and the motion is then unbiased; with
// exact calibration the estimate stays near 0. With a deadband of 0.1 px
// (disparity_offset_deadband) the same: 0.3 px leaves the band.
TEST(Ml, EstimatesDisparityOffsetOverASequence) {
  const StereoCamera cam = testing::KittiLikeCamera();
  for (const double deadband : {0.0, 0.1})
  for (const double delta_true : {0.0, 0.3}) {
    MlOptions o;
    o.residual = "reprojection";
    o.estimate_disparity_offset = true;
    o.disparity_offset_deadband = deadband;
    auto with = MakeMlSolver(o);
    o.estimate_disparity_offset = false;
    auto without = MakeMlSolver(o);
    ASSERT_TRUE(with.ok() && without.ok());
    double err_with = 0.0, err_without = 0.0;
    std::string why;
    ASSERT_TRUE(testing::RunOffsetSequence(cam, delta_true, **with, **without, &err_with,
                                           &err_without, &why))
        << why;
    const MlSolver* diag = with->get();
    ASSERT_NE(diag, nullptr);
    std::cout << "deadband " << deadband << " delta true " << delta_true << " estimated "
              << diag->disparity_offset()
              << " +- " << diag->disparity_offset_sigma() << "; mean translation error "
              << err_with << " m (estimated) vs " << err_without << " m (not)\n";
    EXPECT_NEAR(diag->disparity_offset(), delta_true, 0.06);
    if (delta_true > 0.0) {
      EXPECT_LT(err_with, 0.7 * err_without);
    }
    // Reset() forgets the estimate.
    (*with)->Reset();
    EXPECT_EQ(diag->disparity_offset(), 0.0);
  }
  MlOptions bad;
  bad.residual = "reprojection";
  bad.disparity_offset_deadband = -0.1;
  const auto refused = MakeMlSolver(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("disparity_offset_deadband"), std::string::npos)
      << refused.status().ToString();
}

// A point whose two frames cannot be explained at any finite depth (a
// 4 px-disparity point at ~97 m that moves 18 px towards the image centre
// while the car drives 2.7 m forward) walks off to infinity during the
// reprojection fit; once held there it stopped every later step from
// descending, and the frame failed as "diverging" (session 9, highway seeds 2
// and 3). It now leaves the problem and the fit converges on the others.
// Mean translation error along a 1 m forward step over 1000 noisy frames
// (150 points 3-60 m, Gaussian pixel noise `sigma`), in metres.
double MeanForwardError(const char* residual, double sigma) {
  const StereoCamera cam = testing::KittiLikeCamera();
  MlOptions o;
  o.residual = residual;
  auto solver = MakeMlSolver(o);
  std::mt19937 rng(3);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0, 0, 1.0);
  double sum = 0;
  int n = 0;
  for (int k = 0; k < 1000; ++k) {
    auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 150, 3, 60, &rng),
                               NoiseModel{PixelNoise::kGaussian, sigma}, &rng);
    MotionEstimate e = SolveWith(**solver, s, cam);
    if (!e.success) continue;
    sum += e.T_prev_curr.translation().z() - 1.0;
    ++n;
  }
  EXPECT_EQ(n, 1000) << residual;
  return sum / std::max(n, 1);
}

// Scale bias under pixel noise (session 24). The 3-D residual (Matthies)
// fits triangulated points, whose depth errors are not Gaussian and grow as
// Z^2: its step comes out short by ~sigma^2 (measured -0.15 / -1.16 / -3.06 mm
// per metre at 0.1 / 0.3 / 0.5 px, standard error 0.02-0.09). The reprojection
// residual estimates the points from the pixels and is unbiased to within its
// spread (-0.03 / -0.10 / -0.17 mm, standard error 0.02-0.09): one reason
// best.yaml and johansson.yaml use it.
TEST(Ml, ReprojectionResidualKeepsTheScaleUnderNoise) {
  const double reproj = MeanForwardError("reprojection", 0.5);
  const double matthies = MeanForwardError("3d", 0.5);
  std::cout << "[ml] mean forward error at 0.5 px: reprojection " << reproj * 1e3
            << " mm, 3d " << matthies * 1e3 << " mm per 1 m step\n";
  EXPECT_LT(std::abs(reproj), 0.0005);  // 0.05 % of the step, ~6 standard errors
  EXPECT_LT(matthies, -0.002);          // the faithful residual's known bias
}

TEST(Ml, PointWithNoFiniteDepthLeavesTheProblem) {
  const StereoCamera cam = testing::KittiLikeCamera();
  int failed = 0, trials = 0;
  double worst = 0.0;
  for (const bool offset : {false, true}) {
    for (int seed = 0; seed < 10; ++seed) {
      std::mt19937 rng(40 + seed);
      MlOptions o;
      o.residual = "reprojection";
      o.estimate_disparity_offset = offset;
      auto solver = MakeMlSolver(o);
      ASSERT_TRUE(solver.ok());
      Eigen::Isometry3d T = testing::RandomMotion(0.01, 0.05, &rng);
      T.translation().z() += 2.7;
      NoiseModel noise;
      noise.type = PixelNoise::kGaussian;
      noise.magnitude = 0.3;
      auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 200, 5, 60, &rng),
                                 noise, &rng);
      ASSERT_GT(s.prev.size(), 100u);
      // The bad point: disparity 4 px in both frames, 18 px inward in the current one.
      StereoFeature p = s.prev[0], c = s.curr[0];
      p.left.uv = Eigen::Vector2d(cam.cx + 118.0, cam.cy + 15.0);
      p.right.uv = p.left.uv - Eigen::Vector2d(4.0, 0.0);
      c.left.uv = Eigen::Vector2d(cam.cx + 100.0, cam.cy + 12.0);
      c.right.uv = c.left.uv - Eigen::Vector2d(4.0, 0.0);
      for (StereoFeature* f : {&p, &c}) {
        ASSERT_TRUE(cam.Triangulate(f->left.uv, f->right.uv, &f->p_cam));
        const Eigen::Matrix<double, 3, 4> J =
            testing::TriangulationJacobian(cam, f->left.uv, f->right.uv);
        f->covariance = noise.Variance() * J * J.transpose();
      }
      s.prev.push_back(p);
      s.curr.push_back(c);
      s.inlier.push_back(1);
      const MotionEstimate e = SolveWith(**solver, s, cam);
      ++trials;
      if (!e.success) {
        ++failed;
        ADD_FAILURE() << "offset " << offset << " seed " << seed << ": " << e.failure_reason;
        continue;
      }
      worst = std::max(worst, (e.T_prev_curr.translation() - T.translation()).norm());
    }
  }
  std::cout << failed << " of " << trials << " failed; worst translation error " << worst
            << " m\n";
  EXPECT_LT(worst, 0.05);
}

}  // namespace
}  // namespace vo
