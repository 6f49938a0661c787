// vo-test-libs: vo_core
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/camera.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "support/cameras.h"

namespace vo {
namespace {

StereoCamera Kitti() { return testing::Kitti06Camera(); }

TEST(StereoCamera, AcceptsKittiCalibration) { EXPECT_TRUE(Kitti().Validate().ok()); }

TEST(StereoCamera, RejectsNonsenseNamingTheField) {
  struct Case {
    const char* field;
    void (*mutate)(StereoCamera*);
  } cases[] = {
      {"camera.fx", [](StereoCamera* c) { c->fx = 0; }},
      {"camera.fy", [](StereoCamera* c) { c->fy = -3; }},
      {"camera.baseline", [](StereoCamera* c) { c->baseline = 0; }},
      {"camera.fx", [](StereoCamera* c) { c->fx = std::numeric_limits<double>::quiet_NaN(); }},
      {"camera.cx", [](StereoCamera* c) { c->cx = 5000; }},
      {"camera.cy", [](StereoCamera* c) { c->cy = -1; }},
      {"camera.width", [](StereoCamera* c) { c->width = 0; }},
  };
  for (const Case& k : cases) {
    StereoCamera c = Kitti();
    k.mutate(&c);
    Status s = c.Validate();
    ASSERT_FALSE(s.ok()) << k.field;
    EXPECT_NE(s.message().find(k.field), std::string::npos) << s.message();
  }
}

TEST(StereoCamera, RejectsImageSizeMismatch) {
  StereoCamera c = Kitti();
  cv::Mat a(370, 1226, CV_8UC1), b(371, 1226, CV_8UC1), color(370, 1226, CV_8UC3);
  EXPECT_TRUE(c.ValidateImages(a, a).ok());
  EXPECT_FALSE(c.ValidateImages(a, b).ok());
  EXPECT_FALSE(c.ValidateImages(color, a).ok());
  EXPECT_FALSE(c.ValidateImages(b, b).ok());
  EXPECT_FALSE(c.ValidateImages(cv::Mat(), a).ok());
}

TEST(StereoCamera, ProjectTriangulateRoundTrip) {
  StereoCamera c = Kitti();
  Eigen::Vector3d p(1.5, -0.7, 12.0), q;
  ASSERT_TRUE(c.Triangulate(c.ProjectLeft(p), c.ProjectRight(p), &q));
  EXPECT_LT((p - q).norm(), 1e-9);
}

TEST(StereoCamera, FundamentalMatrixSatisfiesEpipolarConstraint) {
  StereoCamera c = Kitti();
  Eigen::Matrix3d F = c.FundamentalLeftRight();
  for (Eigen::Vector3d p : {Eigen::Vector3d(1, 2, 10), Eigen::Vector3d(-3, 0.5, 30)}) {
    Eigen::Vector3d xl = c.ProjectLeft(p).homogeneous();
    Eigen::Vector3d xr = c.ProjectRight(p).homogeneous();
    EXPECT_NEAR(xr.dot(F * xl) / F.norm(), 0.0, 1e-9);
  }
}

TEST(StereoRectifier, RectifiesAnIdealRigToTheSameCamera) {
  CalibratedStereo s;
  s.left.fx = s.left.fy = 500;
  s.left.cx = 320;
  s.left.cy = 240;
  s.left.width = 640;
  s.left.height = 480;
  s.right = s.left;
  s.T_right_left.translation() = Eigen::Vector3d(-0.1, 0, 0);
  auto r = StereoRectifier::Create(s);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_NEAR(r->camera().baseline, 0.1, 1e-9);
  EXPECT_NEAR(r->camera().fx, 500, 1e-6);
}

TEST(StereoRectifier, RejectsWrongSignBaselineAndBadIntrinsics) {
  CalibratedStereo s;
  s.left.fx = s.left.fy = 500;
  s.left.cx = 320;
  s.left.cy = 240;
  s.left.width = 640;
  s.left.height = 480;
  s.right = s.left;
  s.T_right_left.translation() = Eigen::Vector3d(0.1, 0, 0);  // right camera on the left
  EXPECT_FALSE(StereoRectifier::Create(s).ok());
  s.T_right_left.translation() = Eigen::Vector3d(-0.1, 0, 0);
  s.right.fx = 0;
  Status st = StereoRectifier::Create(s).status();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("right.fx"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace vo
