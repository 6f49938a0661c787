// vo-test-libs: vo_core vo_geometry_so3 vo_outlier_rejector_rigidity vo_outlier_rejector_pair_scores
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/outlier_rejector/rigidity.h"

#include <gtest/gtest.h>

#include <iostream>
#include <limits>
#include <random>

#include "vo/testing/motion_fixtures.h"

namespace vo {
namespace {

using testing::NoiseModel;
using testing::PixelNoise;

struct Rates {
  int outliers = 0, outliers_removed = 0, inliers = 0, inliers_kept = 0;
};

void Count(const std::vector<bool>& is_out, const std::vector<std::uint8_t>& in, Rates* r) {
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (is_out[i]) {
      ++r->outliers;
      r->outliers_removed += in[i] ? 0 : 1;
    } else {
      ++r->inliers;
      r->inliers_kept += in[i] ? 1 : 0;
    }
  }
}

Rates RunTrials(const RigidityOptions& o, const StereoCamera& cam, int trials, double fraction,
                int seed) {
  auto rej = MakeRigidityRejector(o);
  EXPECT_TRUE(rej.ok());
  std::mt19937 rng(seed);
  Rates r;
  for (int t = 0; t < trials; ++t) {
    const Eigen::Isometry3d T = testing::RandomMotion(0.1, 1.5, &rng);
    auto s = testing::MakePair(cam, T, testing::RandomPointsInView(cam, 120, 3, 30, &rng),
                               NoiseModel{PixelNoise::kGaussian, 0.5}, &rng);
    auto is_out = testing::InjectGrossOutliers(&s, cam, fraction, &rng);
    RejectionInput in;
    in.prev = &s.prev;
    in.curr = &s.curr;
    in.camera = &cam;
    std::vector<std::uint8_t> mask = s.inlier;
    EXPECT_TRUE((*rej)->Reject(in, &mask).ok());
    Count(is_out, mask, &r);
  }
  return r;
}

TEST(Rigidity, RemovesThirtyPercentGrossOutliers) {
  const StereoCamera cam = testing::KittiLikeCamera();
  struct Case {
    const char* label;
    RigidityOptions o;
  };
  std::vector<Case> cases(3);
  cases[0].label = "mean, all pairs";
  cases[1].label = "median, all pairs";
  cases[1].o.score = "median";
  cases[1].o.threshold = 3.0;
  cases[2].label = "mean, 30 random partners";
  cases[2].o.max_partners = 30;
  for (const Case& c : cases) {
    Rates r = RunTrials(c.o, cam, 20, 0.3, 41);
    const double removed = double(r.outliers_removed) / r.outliers;
    const double kept = double(r.inliers_kept) / r.inliers;
    std::cout << "[rigidity] " << c.label << ": outliers removed " << 100 * removed << " % ("
              << r.outliers << "), inliers kept " << 100 * kept << " % (" << r.inliers << ")\n";
    RecordProperty(std::string("removed ") + c.label, std::to_string(removed));
    EXPECT_GE(removed, 0.95) << c.label;
    EXPECT_GE(kept, 0.95) << c.label;
  }
}

TEST(Rigidity, KeepsCleanData) {
  const StereoCamera cam = testing::KittiLikeCamera();
  Rates r = RunTrials(RigidityOptions(), cam, 20, 0.0, 42);
  const double kept = double(r.inliers_kept) / r.inliers;
  std::cout << "[rigidity] no outliers: inliers kept " << 100 * kept << " %\n";
  EXPECT_GE(kept, 0.98);
}

TEST(Rigidity, DeterministicSubsamplingAndBadPoints) {
  const StereoCamera cam = testing::KittiLikeCamera();
  std::mt19937 rng(43);
  auto s = testing::MakePair(cam, testing::RandomMotion(0.1, 1.0, &rng),
                             testing::RandomPointsInView(cam, 80, 3, 30, &rng),
                             NoiseModel{PixelNoise::kGaussian, 0.5}, &rng);
  testing::InjectGrossOutliers(&s, cam, 0.3, &rng);
  s.prev[5].covariance(0, 0) = std::numeric_limits<double>::quiet_NaN();
  RigidityOptions o;
  o.max_partners = 10;
  o.seed = 7;
  RejectionInput in;
  in.prev = &s.prev;
  in.curr = &s.curr;
  in.camera = &cam;
  std::vector<std::uint8_t> m1 = s.inlier, m2 = s.inlier;
  ASSERT_TRUE((*MakeRigidityRejector(o))->Reject(in, &m1).ok());
  ASSERT_TRUE((*MakeRigidityRejector(o))->Reject(in, &m2).ok());
  EXPECT_EQ(m1, m2);
  EXPECT_EQ(m1[5], 0);
  // Entries already out stay out; sizes must match.
  std::vector<std::uint8_t> wrong(3, 1);
  EXPECT_FALSE((*MakeRigidityRejector(o))->Reject(in, &wrong).ok());
  EXPECT_EQ((*MakeRigidityRejector(o))->phase(), RejectorPhase::kBeforeFit);
  EXPECT_EQ((*MakeRigidityRejector(o))->name(), "rigidity");
  o.score = "bogus";
  EXPECT_FALSE(MakeRigidityRejector(o).ok());
}

}  // namespace
}  // namespace vo
