// vo-test-libs: vo_core vo_outlier_rejector_ransac_f vo_outlier_rejector_epipolar_inliers vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/outlier_rejector/ransac_f.h"

#include <random>

#include <gtest/gtest.h>

#include "support/cameras.h"

#include "vo/geometry/so3.h"

namespace vo {
namespace {

StereoCamera Kitti() { return testing::Kitti06Camera(); }

struct Scene {
  std::vector<StereoFeature> prev, curr;
  std::vector<bool> outlier;
};

// n points seen before and after a motion; a fraction of the current
// observations replaced by those of a different random point (gross mismatches).
Scene MakeScene(int n, double outlier_fraction, unsigned seed, double noise_px = 0.3) {
  const StereoCamera cam = Kitti();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-15, 15), uy(-2, 3), uz(5, 60), u01(0, 1);
  std::normal_distribution<double> noise(0, noise_px);
  Eigen::Isometry3d T_prev_curr = Eigen::Isometry3d::Identity();
  T_prev_curr.linear() = ExpSO3(Eigen::Vector3d(0.01, 0.03, -0.005));
  T_prev_curr.translation() = Eigen::Vector3d(0.1, -0.02, 0.9);
  auto observe = [&](const Eigen::Vector3d& p) {
    StereoFeature f;
    f.p_cam = p;
    f.left.uv = cam.ProjectLeft(p) + Eigen::Vector2d(noise(rng), noise(rng));
    f.right.uv = cam.ProjectRight(p) + Eigen::Vector2d(noise(rng), noise(rng));
    return f;
  };
  Scene s;
  while (static_cast<int>(s.prev.size()) < n) {
    const Eigen::Vector3d p_prev(ux(rng), uy(rng), uz(rng));
    const Eigen::Vector3d p_curr = T_prev_curr.inverse() * p_prev;
    if (p_curr.z() < 2.0) continue;
    s.prev.push_back(observe(p_prev));
    const bool out = u01(rng) < outlier_fraction;
    s.curr.push_back(observe(out ? Eigen::Vector3d(ux(rng), uy(rng), uz(rng)) : p_curr));
    s.outlier.push_back(out);
  }
  return s;
}

std::unique_ptr<RansacFRejector> Make(const RansacFOptions& o = {}) {
  auto r = MakeRansacFRejector(o);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return std::move(r).value();
}

// The left-image positions of the scene's tracks, current and previous.
void LeftImagePoints(const Scene& s, std::vector<Eigen::Vector2d>* c,
                     std::vector<Eigen::Vector2d>* p) {
  for (std::size_t i = 0; i < s.prev.size(); ++i) {
    c->push_back(s.curr[i].left.uv);
    p->push_back(s.prev[i].left.uv);
  }
}

TEST(RansacF, EightPointIsExactOnCleanData) {
  const Scene s = MakeScene(30, 0.0, 1, 0.0);
  std::vector<Eigen::Vector2d> c, p;
  LeftImagePoints(s, &c, &p);
  Eigen::Matrix3d F;
  ASSERT_TRUE(FundamentalEightPoint(c, p, &F));
  EXPECT_NEAR(F.jacobiSvd().singularValues()(2), 0.0, 1e-12);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d l = F * c[i].homogeneous();
    EXPECT_LT(std::abs(p[i].homogeneous().dot(l)) / l.head<2>().norm(), 1e-6);
  }
  EXPECT_FALSE(FundamentalEightPoint({c.begin(), c.begin() + 7}, {p.begin(), p.begin() + 7}, &F));
}

// A minimal sample (8 points) takes the Householder null vector, more points
// the eigenvector of A^T A: on clean data both are the scene's F (up to sign).
TEST(RansacF, MinimalSampleNullVectorIsTheLeastSquaresF) {
  const Scene s = MakeScene(30, 0.0, 3, 0.0);
  std::vector<Eigen::Vector2d> c, p;
  LeftImagePoints(s, &c, &p);
  Eigen::Matrix3d F8, F9;
  ASSERT_TRUE(FundamentalEightPoint({c.begin(), c.begin() + 8}, {p.begin(), p.begin() + 8}, &F8));
  ASSERT_TRUE(FundamentalEightPoint({c.begin(), c.begin() + 9}, {p.begin(), p.begin() + 9}, &F9));
  EXPECT_LT(std::min((F8 - F9).norm(), (F8 + F9).norm()), 1e-8);
  for (std::size_t i = 0; i < c.size(); ++i) {  // the points outside the sample too
    const Eigen::Vector3d l = F8 * c[i].homogeneous();
    EXPECT_LT(std::abs(p[i].homogeneous().dot(l)) / l.head<2>().norm(), 1e-6) << i;
  }
}

TEST(RansacF, RemovesInjectedGrossOutliers) {
  const Scene s = MakeScene(300, 0.3, 2);
  const StereoCamera cam = Kitti();
  auto rej = Make();
  EXPECT_EQ(rej->name(), "ransac_f");
  EXPECT_EQ(rej->phase(), RejectorPhase::kBeforeFit);
  std::vector<std::uint8_t> mask(s.prev.size(), 1);
  RejectionInput in;
  in.prev = &s.prev;
  in.curr = &s.curr;
  in.camera = &cam;
  ASSERT_TRUE(rej->Reject(in, &mask).ok());
  int out_total = 0, out_kept = 0, in_total = 0, in_kept = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    (s.outlier[i] ? out_total : in_total)++;
    (s.outlier[i] ? out_kept : in_kept) += mask[i];
  }
  const auto& st = rej->stats();
  std::printf("outliers kept %d/%d, inliers kept %d/%d; per combination inliers %d %d %d %d, "
              "iterations %d %d %d %d\n", out_kept, out_total, in_kept, in_total, st.inliers[0],
              st.inliers[1], st.inliers[2], st.inliers[3], st.iterations[0], st.iterations[1],
              st.iterations[2], st.iterations[3]);
  EXPECT_TRUE(st.tested);
  EXPECT_LE(out_kept, 0.05 * out_total);
  EXPECT_GE(in_kept, 0.9 * in_total);
  EXPECT_EQ(st.kept, out_kept + in_kept);

  // Deterministic for a fixed seed (also across repeated calls).
  std::vector<std::uint8_t> again(s.prev.size(), 1);
  ASSERT_TRUE(rej->Reject(in, &again).ok());
  EXPECT_EQ(again, mask);
  auto other = Make();
  std::vector<std::uint8_t> third(s.prev.size(), 1);
  ASSERT_TRUE(other->Reject(in, &third).ok());
  EXPECT_EQ(third, mask);

  // "majority" keeps at least as many as "all".
  RansacFOptions maj;
  maj.consensus = "majority";
  auto rm = Make(maj);
  std::vector<std::uint8_t> m2(s.prev.size(), 1);
  ASSERT_TRUE(rm->Reject(in, &m2).ok());
  int k_all = 0, k_maj = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    k_all += mask[i];
    k_maj += m2[i];
  }
  EXPECT_GE(k_maj, k_all);
}

TEST(RansacF, OnlyClearsAndRespectsIncomingMask) {
  const Scene s = MakeScene(120, 0.2, 3);
  const StereoCamera cam = Kitti();
  auto rej = Make();
  std::vector<std::uint8_t> mask(s.prev.size(), 1);
  for (std::size_t i = 0; i < mask.size(); i += 3) mask[i] = 0;
  const std::vector<std::uint8_t> before = mask;
  RejectionInput in{&s.prev, &s.curr, &cam, nullptr};
  ASSERT_TRUE(rej->Reject(in, &mask).ok());
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!before[i]) {
      EXPECT_EQ(mask[i], 0);
    }
  }
}

TEST(RansacF, TooFewAndNoConsensusLeaveTheMaskAndAreCounted) {
  const StereoCamera cam = Kitti();
  auto rej = Make();
  const RansacFRejector* diag = rej.get();
  Scene few = MakeScene(7, 0.0, 4);
  std::vector<std::uint8_t> mask(7, 1);
  RejectionInput in{&few.prev, &few.curr, &cam, nullptr};
  ASSERT_TRUE(rej->Reject(in, &mask).ok());
  EXPECT_EQ(mask, std::vector<std::uint8_t>(7, 1));
  EXPECT_EQ(diag->stats().too_few_frames, 1);
  EXPECT_FALSE(diag->stats().tested);

  Scene junk = MakeScene(60, 1.0, 5);  // every correspondence is random
  std::vector<std::uint8_t> m(60, 1);
  RansacFOptions o;
  o.min_inliers = 30;
  auto strict = Make(o);
  RejectionInput jin{&junk.prev, &junk.curr, &cam, nullptr};
  ASSERT_TRUE(strict->Reject(jin, &m).ok());
  const auto& st = strict->stats();
  EXPECT_EQ(st.no_consensus_frames, 1);
  EXPECT_EQ(m, std::vector<std::uint8_t>(60, 1));

  std::vector<std::uint8_t> wrong(5, 1);
  EXPECT_FALSE(rej->Reject(in, &wrong).ok());
  RansacFOptions bad;
  bad.consensus = "any";
  EXPECT_FALSE(MakeRansacFRejector(bad).ok());
}

}  // namespace
}  // namespace vo
