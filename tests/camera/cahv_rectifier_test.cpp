// vo-test-libs: vo_camera vo_core
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// CahvStereoRectifier: an aligned pinhole pair is left unchanged; a toed-in,
// distorted CAHVOR / fisheye CAHVORE pair becomes an epipolar-aligned pinhole
// pair whose maps are the raw models' projections of the output rays.
#include "vo/camera/cahv_rectifier.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace vo {
namespace {

CahvModel AlignedPinhole(double fx, double fy, double cx, double cy, double x) {
  CahvModel m;
  m.C = Eigen::Vector3d(x, 0, 0);
  m.A = Eigen::Vector3d::UnitZ();
  m.H = Eigen::Vector3d(fx, 0, cx);
  m.V = Eigen::Vector3d(0, fy, cy);
  m.width = 1241;
  m.height = 376;
  return m;
}

// A navcam-like CAHVOR rotated by R_world_cam at C.
CahvorModel Navcam(const Eigen::Matrix3d& R, const Eigen::Vector3d& C, double hc) {
  CahvorModel m;
  m.cahv.C = C;
  m.cahv.A = R.col(2);
  m.cahv.H = 772.5 * R.col(0) + hc * R.col(2);
  m.cahv.V = 770.0 * R.col(1) + 241.0 * R.col(2);
  m.cahv.width = 640;
  m.cahv.height = 480;
  m.O = (R.col(2) + 0.004 * R.col(0)).normalized();
  m.R = Eigen::Vector3d(0.0, -0.18, 0.05);
  return m;
}

Eigen::Matrix3d Rot(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

TEST(CahvStereoRectifier, AlignedPinholePairIsUnchanged) {
  const double fx = 718.856, cx = 607.1928, cy = 185.2157, b = 0.5371657;
  auto r = CahvStereoRectifier::Create(CahvFamilyModel{AlignedPinhole(fx, fx, cx, cy, 0)},
                                       CahvFamilyModel{AlignedPinhole(fx, fx, cx, cy, b)});
  ASSERT_TRUE(r.ok()) << r.status().message();
  const StereoCamera& c = r->camera();
  EXPECT_EQ(c.fx, fx);  // to the bit: the same as calib.txt
  EXPECT_EQ(c.fy, fx);
  EXPECT_EQ(c.cx, cx);
  EXPECT_EQ(c.cy, cy);
  EXPECT_EQ(c.baseline, b);
  EXPECT_EQ(c.width, 1241);
  EXPECT_LT((r->R_rect_world() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  double worst = 0;
  for (const cv::Mat* m : {&r->map_left_x(), &r->map_right_x()}) {
    for (int v = 0; v < m->rows; v += 7)
      for (int u = 0; u < m->cols; u += 7) worst = std::max(worst, std::abs(static_cast<double>(m->at<float>(v, u)) - u));
  }
  EXPECT_LT(worst, 1e-3);
  cv::Mat raw(376, 1241, CV_8UC1), left, right;
  cv::randu(raw, 0, 256);
  ASSERT_TRUE(r->Rectify(raw, raw, &left, &right).ok());
  EXPECT_EQ(cv::norm(left, raw, cv::NORM_INF), 0.0) << "the maps must be the identity";
  EXPECT_EQ(cv::norm(right, raw, cv::NORM_INF), 0.0);
}

// Toed-in (2 deg each), rolled, distorted: the output must be epipolar
// aligned and its maps the raw projections of the output rays.
template <class Model>
void CheckAligned(const Model& lm, const Model& rm, CahvCoverage coverage, const char* name) {
  CahvRectifyOptions o;
  o.coverage = coverage;
  auto r = CahvStereoRectifier::Create(CahvFamilyModel{lm}, CahvFamilyModel{rm}, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const StereoCamera& cam = r->camera();
  // Points in front: the rectified projections share a row and triangulate
  // back to the point (in the rectified left frame).
  double worst_row = 0, worst_xyz = 0, worst_map = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p_rect(-3.0 + 6.0 * ((i * 37) % 101) / 100.0,
                                 -2.0 + 4.0 * ((i * 53) % 97) / 96.0, 4.0 + 0.2 * i);
    const Eigen::Vector3d P = lm.cahv.C + r->R_rect_world().transpose() * p_rect;
    Eigen::Vector2d xl, xr;
    ASSERT_TRUE(r->rectified_left().Project(P, &xl));
    ASSERT_TRUE(r->rectified_right().Project(P, &xr));
    worst_row = std::max(worst_row, std::abs(xl.y() - xr.y()));
    Eigen::Vector3d q;
    ASSERT_TRUE(cam.Triangulate(xl, xr, &q));
    worst_xyz = std::max(worst_xyz, (q - p_rect).norm() / p_rect.norm());
    // The map at the rectified pixel is the raw projection of P.
    const int u = static_cast<int>(std::lround(xl.x())), v = static_cast<int>(std::lround(xl.y()));
    if (u < 0 || v < 0 || u >= cam.width || v >= cam.height) continue;
    CameraRay ray;
    ASSERT_TRUE(r->rectified_left().Unproject(Eigen::Vector2d(u, v), &ray));
    Eigen::Vector2d raw;
    ASSERT_TRUE(lm.Project(ray.origin + 1000.0 * ray.direction, &raw));
    worst_map = std::max(worst_map, std::hypot(r->map_left_x().template at<float>(v, u) - raw.x(),
                                               r->map_left_y().template at<float>(v, u) - raw.y()));
  }
  EXPECT_LT(worst_row, 1e-9) << name;
  EXPECT_LT(worst_xyz, 1e-9) << name;
  EXPECT_LT(worst_map, 2e-3) << name;
  // kValid: every output pixel maps inside both raw images; kAll: every raw
  // edge pixel appears in the output.
  int outside = 0, total = 0;
  for (const cv::Mat* m : {&r->map_left_x(), &r->map_right_x()}) {
    const cv::Mat& my = m == &r->map_left_x() ? r->map_left_y() : r->map_right_y();
    for (int v = 0; v < m->rows; ++v)
      for (int u = 0; u < m->cols; ++u) {
        const float x = m->at<float>(v, u), y = my.at<float>(v, u);
        ++total;
        outside += x < -0.5f || y < -0.5f || x > lm.cahv.width - 0.5f || y > lm.cahv.height - 0.5f;
      }
  }
  std::printf("%s %s: fx %.2f fy %.2f cx %.2f cy %.2f, %d of %d output pixels outside the raw image\n",
              name, coverage == CahvCoverage::kValid ? "valid" : "all", cam.fx, cam.fy, cam.cx,
              cam.cy, outside, total);
  if (coverage == CahvCoverage::kValid) {
    EXPECT_LE(outside, total / 1000) << name;
  } else {
    EXPECT_GT(outside, 0) << name << ": kAll shows the black border around the raw images";
    for (const Model* m : {&lm, &rm}) {
      for (const Eigen::Vector2d& px : {Eigen::Vector2d(0, 0), Eigen::Vector2d(639, 479),
                                        Eigen::Vector2d(0, 240), Eigen::Vector2d(320, 479)}) {
        CameraRay ray;
        ASSERT_TRUE(m->Unproject(px, &ray));
        Eigen::Vector2d x;
        const CahvModel& rect = m == &lm ? r->rectified_left() : r->rectified_right();
        ASSERT_TRUE(rect.Project(ray.origin + 1000.0 * ray.direction, &x));
        EXPECT_TRUE(x.x() > -1 && x.y() > -1 && x.x() < cam.width && x.y() < cam.height)
            << name << " raw " << px.transpose() << " -> " << x.transpose();
      }
    }
  }
}

TEST(CahvStereoRectifier, ToedInDistortedCahvorPairBecomesEpipolarAligned) {
  const Eigen::Matrix3d base = Rot(0.1, -0.05, 0.0);
  const CahvorModel l = Navcam(base * Rot(0.035, 0.0, 0.01), Eigen::Vector3d(1, 2, 3), 322.0);
  const CahvorModel r = Navcam(base * Rot(-0.035, 0.004, -0.008),
                               Eigen::Vector3d(1, 2, 3) + base * Eigen::Vector3d(0.2, 0.002, -0.001),
                               317.0);
  CheckAligned(l, r, CahvCoverage::kValid, "CAHVOR");
  CheckAligned(l, r, CahvCoverage::kAll, "CAHVOR");
}

TEST(CahvStereoRectifier, FisheyeCahvorePairBecomesEpipolarAligned) {
  auto fisheye = [](const CahvorModel& m) {
    CahvoreModel e;
    e.cahv = m.cahv;
    const Eigen::Vector3d A = m.cahv.A;
    e.cahv.H = 250.0 * (m.cahv.H - m.cahv.hc() * A).normalized() + m.cahv.hc() * A;
    e.cahv.V = 250.0 * (m.cahv.V - m.cahv.vc() * A).normalized() + m.cahv.vc() * A;
    e.O = m.O;
    e.R = Eigen::Vector3d(0, 0.01, -0.002);
    e.E = Eigen::Vector3d(0.003, 0.01, -0.002);
    e.linearity = 0.0;
    return e;
  };
  const CahvorModel l = Navcam(Rot(0.02, 0, 0), Eigen::Vector3d(0, 0, 0), 320.0);
  const CahvorModel r = Navcam(Rot(-0.02, 0, 0), Eigen::Vector3d(0.1, 0, 0), 319.0);
  CheckAligned(fisheye(l), fisheye(r), CahvCoverage::kValid, "CAHVORE fisheye");
}

// The general path (a CAHVOR without distortion is not passed through) finds
// the same camera to rounding.
TEST(CahvStereoRectifier, GeneralPathReproducesAnAlignedPinhole) {
  const double fx = 707.0912, cx = 601.8873, cy = 183.1104;
  const CahvModel l = AlignedPinhole(fx, fx, cx, cy, 0), r = AlignedPinhole(fx, fx, cx, cy, 0.54);
  auto rc = CahvStereoRectifier::Create(CahvFamilyModel{CahvorModel{l, l.A, {0, 0, 0}}},
                                        CahvFamilyModel{CahvorModel{r, r.A, {0, 0, 0}}});
  ASSERT_TRUE(rc.ok()) << rc.status().message();
  EXPECT_NEAR(rc->camera().fx, fx, 1e-9);
  EXPECT_NEAR(rc->camera().fy, fx, 1e-9);
  EXPECT_NEAR(rc->camera().cx, cx, 1e-9);
  EXPECT_NEAR(rc->camera().cy, cy, 1e-9);
}

TEST(CahvStereoRectifier, RefusesWhatItCannotRectify) {
  const CahvModel l = AlignedPinhole(700, 700, 600, 180, 0);
  CahvModel r = l;
  EXPECT_FALSE(CahvStereoRectifier::Create(CahvFamilyModel{l}, CahvFamilyModel{r}).ok()) << "zero baseline";
  r.C = Eigen::Vector3d(0, 0.3, 0);
  auto s = CahvStereoRectifier::Create(CahvFamilyModel{l}, CahvFamilyModel{r});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kUnimplemented) << s.status().message();
  r.C = Eigen::Vector3d(-0.5, 0, 0);
  s = CahvStereoRectifier::Create(CahvFamilyModel{l}, CahvFamilyModel{r});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("swap"), std::string::npos) << s.status().message();
  r.C = Eigen::Vector3d(0.5, 0, 0);
  CahvModel no_size = l;
  no_size.width = 0;
  s = CahvStereoRectifier::Create(CahvFamilyModel{no_size}, CahvFamilyModel{r});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("Dimensions"), std::string::npos);
  CahvRectifyOptions o;
  o.max_half_angle_deg = 95;
  s = CahvStereoRectifier::Create(CahvFamilyModel{l}, CahvFamilyModel{r}, o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("max_half_angle_deg"), std::string::npos);
  auto ok = CahvStereoRectifier::Create(CahvFamilyModel{l}, CahvFamilyModel{r});
  ASSERT_TRUE(ok.ok());
  cv::Mat small(10, 10, CV_8UC1, cv::Scalar(0)), a, b;
  EXPECT_FALSE(ok->Rectify(small, small, &a, &b).ok());
}

}  // namespace
}  // namespace vo
