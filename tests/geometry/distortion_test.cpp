// vo-test-libs: vo_core vo_geometry_distortion
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/geometry/distortion.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace vo {
namespace {

PinholeCamera TestCamera() {
  // EuRoC cam0-like intrinsics with a strong k1 and all five terms non-zero.
  PinholeCamera c;
  c.fx = 458.654;
  c.fy = 457.296;
  c.cx = 367.215;
  c.cy = 248.375;
  c.width = 752;
  c.height = 480;
  // EuRoC cam0 k1 k2 p1 p2 plus a small k3 so every term is exercised.
  c.distortion = DistortionFromBrown(-0.28340811, 0.07395907, 0.002, 1.76187114e-04,
                                     2.0546e-05);  // Q1 Q2 Q3 L1 L2
  return c;
}

cv::Mat KMat(const PinholeCamera& c) {
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}
cv::Mat DMat(const PinholeCamera& c) {
  const Distortion& d = c.distortion;
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);  // OpenCV order
}

TEST(Distortion, ThesisNamesMapToOpenCv) {
  const Distortion d = DistortionFromBrown(1, 2, 3, 4, 5);
  EXPECT_EQ(d.k1, 1);
  EXPECT_EQ(d.k2, 2);
  EXPECT_EQ(d.k3, 3);
  EXPECT_EQ(d.p1, 4);
  EXPECT_EQ(d.p2, 5);
}

TEST(Distortion, ForwardMatchesProjectPoints) {
  const PinholeCamera cam = TestCamera();
  std::vector<cv::Point3d> obj;
  std::vector<Eigen::Vector2d> ideal;
  for (int v = 0; v < cam.height; v += 40) {
    for (int u = 0; u < cam.width; u += 40) {
      const double x = (u - cam.cx) / cam.fx, y = (v - cam.cy) / cam.fy;
      obj.emplace_back(x, y, 1.0);
      ideal.emplace_back(u, v);
    }
  }
  std::vector<cv::Point2d> proj;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), KMat(cam), DMat(cam), proj);
  double worst = 0.0;
  for (std::size_t i = 0; i < obj.size(); ++i) {
    const Eigen::Vector2d d = DistortPixel(cam, ideal[i]);
    worst = std::max(worst, (d - Eigen::Vector2d(proj[i].x, proj[i].y)).norm());
  }
  EXPECT_LT(worst, 1e-6) << "px";
}

TEST(Distortion, InverseMatchesUndistortPointsAndRoundTrips) {
  const PinholeCamera cam = TestCamera();
  std::vector<cv::Point2d> dist;
  std::vector<Eigen::Vector2d> dist_e;
  for (int v = 0; v < cam.height; v += 30) {
    for (int u = 0; u < cam.width; u += 30) {
      dist.emplace_back(u, v);
      dist_e.emplace_back(u, v);
    }
  }
  std::vector<cv::Point2d> und;
  // OpenCV's iterative inverse; with enough iterations it is a reference.
  cv::undistortPoints(dist, und, KMat(cam), DMat(cam), cv::noArray(), KMat(cam),
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-15));
  std::vector<Eigen::Vector2d> ours;
  const Status s = UndistortPixels(cam, dist_e, &ours);
  ASSERT_TRUE(s.ok()) << s.ToString();
  double worst_cv = 0.0, worst_rt = 0.0;
  for (std::size_t i = 0; i < dist.size(); ++i) {
    worst_cv = std::max(worst_cv, (ours[i] - Eigen::Vector2d(und[i].x, und[i].y)).norm());
    worst_rt = std::max(worst_rt, (DistortPixel(cam, ours[i]) - dist_e[i]).norm());
  }
  EXPECT_LT(worst_cv, 1e-3) << "px vs cv::undistortPoints";
  EXPECT_LT(worst_rt, 1e-8) << "px round trip";
}

TEST(Distortion, MapsMatchInitUndistortRectifyMap) {
  const PinholeCamera cam = TestCamera();
  cv::Mat mx, my, cx, cy;
  ASSERT_TRUE(BuildUndistortMaps(cam, &mx, &my).ok());
  cv::initUndistortRectifyMap(KMat(cam), DMat(cam), cv::Mat(), KMat(cam),
                              cv::Size(cam.width, cam.height), CV_32FC1, cx, cy);
  double worst = 0.0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      if (mx.at<float>(v, u) < 0) continue;
      worst = std::max<double>(worst, std::hypot(mx.at<float>(v, u) - cx.at<float>(v, u),
                                         my.at<float>(v, u) - cy.at<float>(v, u)));
    }
  }
  EXPECT_LT(worst, 1e-3);  // float maps
  cv::Mat img(cam.height, cam.width, CV_8UC1, cv::Scalar(7)), out;
  EXPECT_TRUE(UndistortImage(cam, img, &out).ok());
  EXPECT_EQ(out.size(), img.size());
  EXPECT_FALSE(UndistortImage(cam, cv::Mat(10, 10, CV_8UC1), &out).ok());
}

TEST(Distortion, BeyondTheFoldIsReportedNotGuessed) {
  // With k3 < 0 the radial polynomial r(1 + k1 r^2 + k2 r^4 + k3 r^6) peaks at
  // r_d ~ 0.93: a distorted radius of 1.0 has no inverse.
  const Distortion d = DistortionFromBrown(-0.28340811, 0.07395907, -0.0104, 0, 0);
  Eigen::Vector2d x;
  EXPECT_FALSE(UndistortNormalized(d, Eigen::Vector2d(0.8, 0.6), &x));
  EXPECT_TRUE(UndistortNormalized(d, Eigen::Vector2d(0.4, 0.3), &x));
}

TEST(Distortion, ZeroDistortionIsIdentityAndBadCameraFails) {
  PinholeCamera cam = TestCamera();
  cam.distortion = Distortion();
  Eigen::Vector2d out;
  EXPECT_TRUE(UndistortPixel(cam, Eigen::Vector2d(10.5, 20.25), &out));
  EXPECT_NEAR((out - Eigen::Vector2d(10.5, 20.25)).norm(), 0.0, 1e-12);
  cam.fx = -1;
  std::vector<Eigen::Vector2d> r;
  EXPECT_FALSE(UndistortPixels(cam, {Eigen::Vector2d(1, 1)}, &r).ok());
}

}  // namespace
}  // namespace vo
