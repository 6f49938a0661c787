// vo-test-libs: vo_objects
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The front end's application of a tracker's sub-pixel corrections
// (src/pipeline/observation_shift.h): the shifted observations and the point
// stay consistent with the rectified camera.
#include "pipeline/observation_shift.h"

#include <gtest/gtest.h>

#include "support/cameras.h"

namespace vo {
namespace internal {
namespace {

StereoFeature Feature(const StereoCamera& cam, const Eigen::Vector3d& p) {
  StereoFeature f;
  f.p_cam = p;
  f.left.uv = cam.ProjectLeft(p);
  f.right.uv = cam.ProjectRight(p);
  f.covariance = Eigen::Matrix3d::Identity() * 1e-4;
  f.covariance(2, 2) = 4e-2;
  f.covariance(0, 2) = f.covariance(2, 0) = 1e-3;
  return f;
}

// curr_offset: both observations move together; the point follows them at
// its depth, so it still projects onto both.
TEST(ObservationShift, BothObservationsKeepTheDisparity) {
  const StereoCamera cam = testing::Kitti06Camera();
  StereoFeature q = Feature(cam, Eigen::Vector3d(1.5, -0.4, 12.0));
  ShiftObservation(Eigen::Vector2d(0.3, -0.2), cam, &q);
  EXPECT_NEAR(q.p_cam.z(), 12.0, 1e-12);
  EXPECT_LT((cam.ProjectLeft(q.p_cam) - q.left.uv).norm(), 1e-9);
  EXPECT_LT((cam.ProjectRight(q.p_cam) - q.right.uv).norm(), 1e-9);
}

// curr_right_offset: the right observation alone moves 0.35 px (the disparity
// grows); the point is the rectified triangulation of the new pair and its
// covariance grows with the depth's fourth power (here it shrinks: closer).
TEST(ObservationShift, TheRightAloneRetriangulates) {
  const StereoCamera cam = testing::Kitti06Camera();
  StereoFeature q = Feature(cam, Eigen::Vector3d(1.5, -0.4, 12.0));
  const double d = q.left.uv.x() - q.right.uv.x();
  const Eigen::Matrix3d cov = q.covariance;
  ASSERT_TRUE(ShiftRightObservation(Eigen::Vector2d(-0.35, 0.0), &q));
  Eigen::Vector3d expected;
  ASSERT_TRUE(cam.Triangulate(q.left.uv, q.right.uv, &expected));
  EXPECT_LT((q.p_cam - expected).norm(), 1e-9) << q.p_cam.transpose() << " vs "
                                                << expected.transpose();
  EXPECT_NEAR(q.left.uv.x() - q.right.uv.x(), d + 0.35, 1e-12);
  EXPECT_LT(q.p_cam.z(), 12.0);
  const double s = d / (d + 0.35);
  EXPECT_LT((q.covariance - cov * std::pow(s, 4)).norm(), 1e-15);
  EXPECT_LT((cam.ProjectLeft(q.p_cam) - q.left.uv).norm(), 1e-9);
  EXPECT_LT((cam.ProjectRight(q.p_cam) - q.right.uv).norm(), 1e-9);
}

// A correction that would make the disparity non-positive is refused and
// leaves the feature as it was.
TEST(ObservationShift, ANonPositiveDisparityIsRefused) {
  const StereoCamera cam = testing::Kitti06Camera();
  StereoFeature q = Feature(cam, Eigen::Vector3d(0.0, 0.0, 300.0));  // d ~ 1.29 px
  const StereoFeature before = q;
  const double d = q.left.uv.x() - q.right.uv.x();
  EXPECT_FALSE(ShiftRightObservation(Eigen::Vector2d(d + 0.1, 0.0), &q));
  EXPECT_EQ(q.right.uv, before.right.uv);
  EXPECT_EQ(q.p_cam, before.p_cam);
  EXPECT_EQ(q.covariance, before.covariance);
}

}  // namespace
}  // namespace internal
}  // namespace vo
