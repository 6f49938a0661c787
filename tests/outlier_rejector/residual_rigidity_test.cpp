// vo-test-libs: vo_core vo_geometry_so3 vo_outlier_rejector_residual_rigidity vo_outlier_rejector_rigidity vo_outlier_rejector_pair_scores vo_motion_solver_schonemann vo_motion_solver_ml
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/outlier_rejector/residual_rigidity.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>

#include "vo/motion_solver/ml.h"
#include "vo/motion_solver/schonemann.h"
#include "vo/outlier_rejector/rigidity.h"
#include "vo/testing/motion_fixtures.h"

namespace vo {
namespace {

using testing::NoiseModel;
using testing::PixelNoise;

MotionEstimate Fit(MotionSolver& solver, const testing::SyntheticPair& s,
                   const std::vector<std::uint8_t>& mask, const StereoCamera& cam) {
  MotionProblem p;
  p.prev = &s.prev;
  p.curr = &s.curr;
  p.inlier = &mask;
  p.camera = &cam;
  MotionEstimate e;
  EXPECT_TRUE(solver.Solve(p, &e).ok());
  return e;
}

// Fit / reject-worst / refit until nothing changes (the kAfterFit loop).
struct LoopResult {
  int outliers = 0, removed = 0, inliers = 0, kept = 0, refits = 0, fallbacks = 0;
  double final_error = 0;
};

void RunLoop(OutlierRejector& rej, MotionSolver& solver, const testing::SyntheticPair& s,
             const std::vector<bool>& is_out, std::vector<std::uint8_t> mask,
             const StereoCamera& cam, LoopResult* r) {
  MotionEstimate e;
  auto fallback = std::move(MakeSchonemannSolver().value());
  for (int it = 0; it < 200; ++it) {
    e = Fit(solver, s, mask, cam);
    ++r->refits;
    if (!e.success) {
      // The solver chain's first link: with many gross outliers ML may not
      // converge; the closed-form fit still ranks the residuals.
      e = Fit(*fallback, s, mask, cam);
      ++r->fallbacks;
    }
    if (!e.success) break;
    RejectionInput in;
    in.prev = &s.prev;
    in.curr = &s.curr;
    in.camera = &cam;
    in.motion = &e;
    std::vector<std::uint8_t> before = mask;
    EXPECT_TRUE(rej.Reject(in, &mask).ok());
    if (mask == before) break;
  }
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (is_out[i]) {
      ++r->outliers;
      r->removed += mask[i] ? 0 : 1;
    } else {
      ++r->inliers;
      r->kept += mask[i] ? 1 : 0;
    }
  }
  if (e.success) r->final_error += RightPerturbationError(e.T_prev_curr, s.T_prev_curr).norm();
}

TEST(ResidualRigidity, RemovesOutliersWithRefitLoop) {
  const StereoCamera cam = testing::KittiLikeCamera();
  auto ml = MakeMlSolver();
  for (const char* test : {"per_axis", "mahalanobis"}) {
    for (double fraction : {0.1, 0.3}) {
      ResidualRigidityOptions o;
      o.test = test;
      auto rej = MakeResidualRigidityRejector(o);
      ASSERT_TRUE(rej.ok());
      std::mt19937 rng(51);
      LoopResult r;
      const int trials = 20;
      for (int t = 0; t < trials; ++t) {
        auto s = testing::MakePair(cam, testing::RandomMotion(0.1, 1.5, &rng),
                                   testing::RandomPointsInView(cam, 100, 3, 30, &rng),
                                   NoiseModel{PixelNoise::kGaussian, 0.5}, &rng);
        auto is_out = testing::InjectGrossOutliers(&s, cam, fraction, &rng);
        RunLoop(**rej, **ml, s, is_out, s.inlier, cam, &r);
      }
      const double removed = double(r.removed) / r.outliers, kept = double(r.kept) / r.inliers;
      std::cout << "[residual_rigidity] test=" << test << " outliers " << 100 * fraction
                << " %: removed " << 100 * removed << " %, inliers kept " << 100 * kept
                << " %, refits/frame " << double(r.refits) / trials << " (ML failed "
                << r.fallbacks << " times, Schonemann used), mean final error "
                << r.final_error / trials << "\n";
      EXPECT_GE(removed, 0.95) << test << " " << fraction;
      // Standalone at 30 % (no rigidity #1 first) the Mahalanobis variant
      // keeps ~93 %: the early, outlier-biased fits push inliers over 3 sigma.
      const bool strict = std::string(test) == "per_axis" || fraction < 0.2;
      EXPECT_GE(kept, strict ? 0.95 : 0.90) << test << " " << fraction;
    }
  }
}

TEST(ResidualRigidity, AfterRigidityTestOne) {
  // The pipeline order of Doc 6.5 p.1: rigidity #1, fit, ML, rigidity #2.
  const StereoCamera cam = testing::KittiLikeCamera();
  auto ml = MakeMlSolver();
  auto rig = MakeRigidityRejector();
  auto rej = MakeResidualRigidityRejector();
  std::mt19937 rng(52);
  LoopResult r;
  for (int t = 0; t < 20; ++t) {
    auto s = testing::MakePair(cam, testing::RandomMotion(0.1, 1.5, &rng),
                               testing::RandomPointsInView(cam, 100, 3, 30, &rng),
                               NoiseModel{PixelNoise::kGaussian, 0.5}, &rng);
    auto is_out = testing::InjectGrossOutliers(&s, cam, 0.3, &rng);
    std::vector<std::uint8_t> mask = s.inlier;
    RejectionInput in;
    in.prev = &s.prev;
    in.curr = &s.curr;
    in.camera = &cam;
    ASSERT_TRUE((*rig)->Reject(in, &mask).ok());
    RunLoop(**rej, **ml, s, is_out, mask, cam, &r);
  }
  const double removed = double(r.removed) / r.outliers, kept = double(r.kept) / r.inliers;
  std::cout << "[residual_rigidity] after rigidity #1, 30 % outliers: removed " << 100 * removed
            << " %, inliers kept " << 100 * kept << " %, mean final error " << r.final_error / 20
            << "\n";
  EXPECT_GE(removed, 0.98);
  EXPECT_GE(kept, 0.95);
}

// The rejection input of `s` judged at its true motion (*truth is filled).
RejectionInput AtTruth(const testing::SyntheticPair& s, const StereoCamera& cam,
                       MotionEstimate* truth) {
  truth->success = true;
  truth->T_prev_curr = s.T_prev_curr;
  RejectionInput in;
  in.prev = &s.prev;
  in.curr = &s.curr;
  in.camera = &cam;
  in.motion = truth;
  return in;
}

TEST(ResidualRigidity, WorstOnlyAndFailedMotion) {
  const StereoCamera cam = testing::KittiLikeCamera();
  std::mt19937 rng(53);
  auto s = testing::MakePair(cam, testing::RandomMotion(0.1, 1.5, &rng),
                             testing::RandomPointsInView(cam, 60, 3, 30, &rng),
                             NoiseModel{PixelNoise::kGaussian, 0.5}, &rng);
  auto is_out = testing::InjectGrossOutliers(&s, cam, 0.3, &rng);
  int n_out = 0;
  for (bool b : is_out) n_out += b;
  ASSERT_GE(n_out, 5);
  MotionEstimate truth;
  RejectionInput in = AtTruth(s, cam, &truth);
  auto rej = MakeResidualRigidityRejector();
  ASSERT_EQ((*rej)->phase(), RejectorPhase::kAfterFit);
  std::vector<std::uint8_t> mask = s.inlier;
  ASSERT_TRUE((*rej)->Reject(in, &mask).ok());
  int removed = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) removed += mask[i] ? 0 : 1;
  EXPECT_EQ(removed, 1);
  ResidualRigidityOptions all;
  all.worst_only = false;
  mask = s.inlier;
  ASSERT_TRUE((*MakeResidualRigidityRejector(all))->Reject(in, &mask).ok());
  int removed_out = 0, removed_in = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) (is_out[i] ? removed_out : removed_in)++;
  }
  EXPECT_EQ(removed_out, n_out);  // the true motion exposes every gross outlier
  EXPECT_LE(removed_in, 2);
  // A failed fit rejects nothing.
  MotionEstimate failed;
  in.motion = &failed;
  mask = s.inlier;
  ASSERT_TRUE((*rej)->Reject(in, &mask).ok());
  EXPECT_EQ(mask, s.inlier);
  // Missing motion is an input error.
  in.motion = nullptr;
  EXPECT_FALSE((*rej)->Reject(in, &mask).ok());
}

// robust_scale: when every point's noise is 3x what its covariance says (a
// blurred frame), a 2-sigma Mahalanobis test judged against the covariances
// removes most of the frame; scaled by the frame's median score it removes
// the gross outliers and keeps the rest. Truth motion, so the counts are the
// test's alone.
TEST(ResidualRigidity, RobustScaleJudgesAgainstTheFramesOwnScatter) {
  const StereoCamera cam = testing::KittiLikeCamera();
  std::mt19937 rng(54);
  auto s = testing::MakePair(cam, testing::RandomMotion(0.1, 1.5, &rng),
                             testing::RandomPointsInView(cam, 200, 3, 30, &rng),
                             NoiseModel{PixelNoise::kGaussian, 1.5}, &rng);
  for (auto* v : {&s.prev, &s.curr}) {
    for (StereoFeature& f : *v) f.covariance /= 9.0;  // claims 0.5 px
  }
  auto is_out = testing::InjectGrossOutliers(&s, cam, 0.1, &rng);
  MotionEstimate truth;
  RejectionInput in = AtTruth(s, cam, &truth);
  for (bool robust : {false, true}) {
    ResidualRigidityOptions o;
    o.test = "mahalanobis";
    o.k_sigma = 2.0;
    o.worst_only = false;
    o.robust_scale = robust;
    std::vector<std::uint8_t> mask = s.inlier;
    ASSERT_TRUE((*MakeResidualRigidityRejector(o))->Reject(in, &mask).ok());
    int out = 0, removed_out = 0, in_pts = 0, kept_in = 0;
    for (std::size_t i = 0; i < mask.size(); ++i) {
      if (is_out[i]) {
        ++out;
        removed_out += mask[i] ? 0 : 1;
      } else {
        ++in_pts;
        kept_in += mask[i] ? 1 : 0;
      }
    }
    std::cout << "[residual_rigidity] 3x understated noise, robust_scale " << robust
              << ": outliers removed " << removed_out << "/" << out << ", inliers kept "
              << kept_in << "/" << in_pts << "\n";
    EXPECT_EQ(removed_out, out);
    if (robust) {
      EXPECT_GE(kept_in, 0.75 * in_pts);
    } else {
      EXPECT_LT(kept_in, 0.5 * in_pts);
    }
  }
}

// Mean forward error of a 1 m step after one reject / refit with the test in
// `space` (the pipeline's kAfterFit loop once: fit all points, reject at that
// fit, refit the rest), Gaussian pixel noise `sigma` on every coordinate.
double ForwardErrorAfterRejection(const char* space, double sigma, int* removed) {
  const StereoCamera cam = testing::KittiLikeCamera();
  MlOptions mo;
  mo.residual = "reprojection";
  auto solver = MakeMlSolver(mo);
  EXPECT_TRUE(solver.ok());
  ResidualRigidityOptions ro;
  ro.test = "mahalanobis";
  ro.k_sigma = 2.0;
  ro.worst_only = false;
  ro.robust_scale = true;
  ro.space = space;
  auto rej = MakeResidualRigidityRejector(ro);
  EXPECT_TRUE(rej.ok());
  std::mt19937 rng(11);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0, 0, 1.0);
  double sum = 0;
  int n = 0;
  *removed = 0;
  for (int k = 0; k < 400; ++k) {
    auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 150, 3, 60, &rng),
                               NoiseModel{PixelNoise::kGaussian, sigma}, &rng);
    std::vector<std::uint8_t> mask(s.prev.size(), 1);
    const MotionEstimate first = Fit(**solver, s, mask, cam);
    if (!first.success) continue;
    RejectionInput in;
    in.prev = &s.prev;
    in.curr = &s.curr;
    in.camera = &cam;
    in.motion = &first;
    EXPECT_TRUE((*rej)->Reject(in, &mask).ok());
    *removed += static_cast<int>(std::count(mask.begin(), mask.end(), 0));
    const MotionEstimate e = Fit(**solver, s, mask, cam);
    if (!e.success) continue;
    sum += e.T_prev_curr.translation().z() - 1.0;
    ++n;
  }
  EXPECT_EQ(n, 400) << space;
  return sum / std::max(n, 1);
}

// The 3-D test (Doc 6.5 p.30) judges Q - R P - T with Gaussian covariances,
// but depth is 1 / disparity: its error is skewed, the far tail longer, and
// longer for the farther P of a forward step. Removing the points beyond 2
// sigma then removes more of one sign of the scale error than of the other,
// and the refit's step comes out long (synthetic drive 5 DN, best.yaml: path
// +0.11 % against +0.05 % with the image-space test). The same test on
// (uL, vL, uR) pixels, where the noise is Gaussian, keeps the scale. Measured
// (400 pairs of 150 points, 3-60 m): 3d +0.92 mm, image -0.11 mm per metre;
// the standard error of either mean is ~0.14 mm.
TEST(ResidualRigidity, ImageSpaceTestKeepsTheScale) {
  int removed_3d = 0, removed_image = 0;
  const double e3d = ForwardErrorAfterRejection("3d", 0.5, &removed_3d);
  const double eimg = ForwardErrorAfterRejection("image", 0.5, &removed_image);
  std::cout << "[residual_rigidity] mean forward error at 0.5 px after reject + refit: 3d "
            << e3d * 1e3 << " mm (" << removed_3d << " removed), image " << eimg * 1e3 << " mm ("
            << removed_image << " removed) per 1 m step\n";
  EXPECT_LT(std::abs(eimg), 0.0005);
  EXPECT_GT(e3d, eimg + 0.0005);
}

TEST(ResidualRigidity, SpaceIsValidated) {
  ResidualRigidityOptions o;
  o.space = "pixels";
  const Status st = o.Validate();
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("space"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace vo
