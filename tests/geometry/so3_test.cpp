// vo-test-libs: vo_core vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/geometry/so3.h"

#include <gtest/gtest.h>

namespace vo {
namespace {

TEST(SO3, ExpLogRoundTrip) {
  Eigen::Vector3d w(0.3, -0.2, 0.9);
  EXPECT_LT((LogSO3(ExpSO3(w)) - w).norm(), 1e-12);
}

TEST(SO3, NearestRotationIsProper) {
  Eigen::Matrix3d M = ExpSO3(Eigen::Vector3d(0.1, 0.2, 0.3));
  M(0, 0) += 1e-3;
  Eigen::Matrix3d R = NearestRotation(M);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(SO3, PerturbationErrorInvertsApply) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ExpSO3(Eigen::Vector3d(0.1, -0.4, 0.2));
  T.translation() = Eigen::Vector3d(1, 2, 3);
  Vector6d d;
  d << 0.01, -0.02, 0.03, 0.1, 0.2, -0.3;
  EXPECT_LT((RightPerturbationError(T, ApplyRightPerturbation(T, d)) - d).norm(), 1e-12);
}

}  // namespace
}  // namespace vo
