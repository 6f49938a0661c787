// vo-test-libs: vo_camera vo_core
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// CAHV / CAHVOR / CAHVORE against independent values: the pinhole formula,
// round trips, central differences for every analytic Jacobian, CAHVOR
// against CAHVORE's L = 1, E = 0 special case (two code paths), and OpenCV's
// pinhole + radial distortion (k1, k2) fitted as a CAHVOR by least squares.
#include "vo/camera/cahv.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

namespace vo {
namespace {

CahvModel Pinhole(double fx, double fy, double cx, double cy, int w, int h) {
  CahvModel m;
  m.C = Eigen::Vector3d(0.1, -0.2, 0.3);
  m.A = Eigen::Vector3d::UnitZ();
  m.H = Eigen::Vector3d(fx, 0, cx);
  m.V = Eigen::Vector3d(0, fy, cy);
  m.width = w;
  m.height = h;
  return m;
}

// A rotated, MER-navcam-like linear part: 1024x1024, 45 deg field of view.
CahvModel RotatedNavcam() {
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1.0, -0.4).normalized())).toRotationMatrix();
  const Eigen::Vector3d Hp = R.col(0), Vp = R.col(1), A = R.col(2);
  CahvModel m;
  m.C = Eigen::Vector3d(0.5, 1.2, -0.8);
  m.A = A;
  m.H = 1236.0 * Hp + 511.3 * A;
  m.V = 1231.0 * Vp + 508.9 * A;
  m.width = 1024;
  m.height = 1024;
  return m;
}

CahvorModel Navcam() {
  CahvorModel m;
  m.cahv = RotatedNavcam();
  // O a little off A, mild barrel distortion.
  m.O = (m.cahv.A + 0.01 * m.cahv.H.normalized().cross(m.cahv.A)).normalized();
  m.R = Eigen::Vector3d(0.0005, -0.12, 0.03);
  return m;
}

// A hazcam-like fisheye: 1024x1024 over ~120 deg, moving pupil.
CahvoreModel Hazcam(double linearity) {
  CahvoreModel m;
  m.cahv = RotatedNavcam();
  const double f = 380.0;
  const Eigen::Vector3d A = m.cahv.A;
  const Eigen::Vector3d Hp = (m.cahv.H - m.cahv.hc() * A).normalized();
  const Eigen::Vector3d Vp = (m.cahv.V - m.cahv.vc() * A).normalized();
  m.cahv.H = f * Hp + 512.0 * A;
  m.cahv.V = f * Vp + 510.0 * A;
  m.O = (A + 0.005 * Hp - 0.003 * Vp).normalized();
  m.R = Eigen::Vector3d(0.001, 0.02, -0.004);
  m.E = Eigen::Vector3d(0.002, 0.01, -0.003);
  m.linearity = linearity;
  return m;
}

std::vector<Eigen::Vector2d> PixelGrid(int w, int h, int steps) {
  std::vector<Eigen::Vector2d> px;
  for (int i = 0; i <= steps; ++i) {
    for (int j = 0; j <= steps; ++j) {
      px.emplace_back((w - 1) * double(i) / steps, (h - 1) * double(j) / steps);
    }
  }
  return px;
}

// The linear part of any of the three models.
const CahvModel& Lin(const CahvModel& m) { return m; }
template <class Model>
const CahvModel& Lin(const Model& m) {
  return m.cahv;
}

template <class Model>
double MaxRoundTripPx(const Model& m, double range_m) {
  double worst = 0.0;
  for (const Eigen::Vector2d& px : PixelGrid(Lin(m).width, Lin(m).height, 16)) {
    CameraRay ray;
    EXPECT_TRUE(m.Unproject(px, &ray)) << px.transpose();
    EXPECT_NEAR(ray.direction.norm(), 1.0, 1e-12);
    Eigen::Vector2d back;
    EXPECT_TRUE(m.Project(ray.origin + range_m * ray.direction, &back)) << px.transpose();
    worst = std::max(worst, (back - px).norm());
  }
  return worst;
}

TEST(CahvModel, PinholeFormula) {
  const CahvModel m = Pinhole(718.856, 720.1, 607.19, 185.22, 1241, 376);
  ASSERT_TRUE(m.Validate().ok());
  const Eigen::Vector3d p(1.5, -0.7, 12.0);
  Eigen::Vector2d px;
  ASSERT_TRUE(m.Project(m.C + p, &px));
  EXPECT_NEAR(px.x(), 718.856 * 1.5 / 12.0 + 607.19, 1e-12);
  EXPECT_NEAR(px.y(), 720.1 * -0.7 / 12.0 + 185.22, 1e-12);
  EXPECT_NEAR(m.hs(), 718.856, 1e-12);
  EXPECT_NEAR(m.vc(), 185.22, 1e-12);
  EXPECT_FALSE(m.Project(m.C - p, &px)) << "behind the camera";
}

TEST(CahvModel, RoundTripBelow1e9Px) {
  EXPECT_LE(MaxRoundTripPx(CahvorModel{RotatedNavcam(), RotatedNavcam().A, {0, 0, 0}}, 7.0), 1e-9);
  const CahvModel m = RotatedNavcam();
  double worst = 0.0;
  for (const Eigen::Vector2d& px : PixelGrid(m.width, m.height, 16)) {
    CameraRay ray;
    ASSERT_TRUE(m.Unproject(px, &ray));
    Eigen::Vector2d back;
    ASSERT_TRUE(m.Project(ray.origin + 7.0 * ray.direction, &back));
    worst = std::max(worst, (back - px).norm());
  }
  std::printf("CAHV round trip: max %.3g px\n", worst);
  EXPECT_LE(worst, 1e-9);
}

TEST(CahvorModel, RoundTripBelow1e9Px) {
  const double worst = MaxRoundTripPx(Navcam(), 7.0);
  std::printf("CAHVOR round trip: max %.3g px\n", worst);
  EXPECT_LE(worst, 1e-9);
}

TEST(CahvoreModel, RoundTripBelow1e9PxForEveryLinearity) {
  for (double L : {1.0, 0.0, 0.34, -0.5}) {
    for (double range : {0.5, 7.0, 200.0}) {
      const double worst = MaxRoundTripPx(Hazcam(L), range);
      std::printf("CAHVORE L = %.2f range %.1f m round trip: max %.3g px\n", L, range, worst);
      EXPECT_LE(worst, 1e-9) << "L = " << L << " range " << range;
    }
  }
}

TEST(CahvoreModel, EqualsCahvorForPerspectiveWithoutPupilShift) {
  const CahvorModel a = Navcam();
  CahvoreModel b;
  b.cahv = a.cahv;
  b.O = a.O;
  b.R = a.R;
  b.linearity = 1.0;
  double worst = 0.0;
  for (const Eigen::Vector2d& px : PixelGrid(1024, 1024, 10)) {
    CameraRay ra, rb;
    ASSERT_TRUE(a.Unproject(px, &ra));
    ASSERT_TRUE(b.Unproject(px, &rb));
    EXPECT_LT((ra.direction - rb.direction).norm(), 1e-12);
    EXPECT_LT((ra.origin - rb.origin).norm(), 1e-15);
    Eigen::Vector2d pa, pb;
    const Eigen::Vector3d P = ra.origin + 3.0 * ra.direction + Eigen::Vector3d(0.01, -0.02, 0.03);
    ASSERT_TRUE(a.Project(P, &pa));
    ASSERT_TRUE(b.Project(P, &pb));
    worst = std::max(worst, (pa - pb).norm());
  }
  EXPECT_LT(worst, 1e-9);
}

// Central differences of Project (in P) and Unproject (in the pixel).
template <class Model>
void CheckProjectJacobian(const Model& m, const char* name) {
  double worst = 0.0;
  for (const Eigen::Vector2d& px : PixelGrid(Lin(m).width, Lin(m).height, 6)) {
    CameraRay ray;
    ASSERT_TRUE(m.Unproject(px, &ray));
    const Eigen::Vector3d P = ray.origin + 4.0 * ray.direction;
    Eigen::Vector2d x0;
    ProjectJacobian J;
    ASSERT_TRUE(m.Project(P, &x0, &J));
    ProjectJacobian N;
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector2d a, b;
      ASSERT_TRUE(m.Project(P + h * Eigen::Vector3d::Unit(k), &a));
      ASSERT_TRUE(m.Project(P - h * Eigen::Vector3d::Unit(k), &b));
      N.col(k) = (a - b) / (2 * h);
    }
    worst = std::max(worst, (J - N).norm() / N.norm());
  }
  std::printf("%s project Jacobian: max relative error %.3g\n", name, worst);
  EXPECT_LT(worst, 1e-6) << name;
}

// Central differences of a ray's direction (or, origin = true, its origin)
// by the pixel.
template <class Model>
UnprojectJacobian NumericUnproject(const Model& m, const Eigen::Vector2d& px, double h,
                                   bool origin) {
  UnprojectJacobian N;
  for (int k = 0; k < 2; ++k) {
    CameraRay a, b;
    EXPECT_TRUE(m.Unproject(px + h * Eigen::Vector2d::Unit(k), &a));
    EXPECT_TRUE(m.Unproject(px - h * Eigen::Vector2d::Unit(k), &b));
    N.col(k) = origin ? (a.origin - b.origin) / (2 * h) : (a.direction - b.direction) / (2 * h);
  }
  return N;
}

template <class Model>
void CheckUnprojectJacobian(const Model& m, const char* name) {
  double worst = 0.0;
  for (const Eigen::Vector2d& px : PixelGrid(Lin(m).width, Lin(m).height, 6)) {
    CameraRay ray;
    UnprojectJacobian J;
    ASSERT_TRUE(m.Unproject(px, &ray, &J));
    const UnprojectJacobian N = NumericUnproject(m, px, 1e-4, false);
    worst = std::max(worst, (J - N).norm() / N.norm());
  }
  std::printf("%s unproject Jacobian: max relative error %.3g\n", name, worst);
  EXPECT_LT(worst, 1e-6) << name;
}

TEST(CahvModel, JacobiansMatchCentralDifferences) {
  CahvorModel wrap{RotatedNavcam(), RotatedNavcam().A, {0, 0, 0}};
  CheckProjectJacobian(wrap.cahv, "CAHV");
  CheckUnprojectJacobian(wrap.cahv, "CAHV");
}

TEST(CahvorModel, JacobiansMatchCentralDifferences) {
  CheckProjectJacobian(Navcam(), "CAHVOR");
  CheckUnprojectJacobian(Navcam(), "CAHVOR");
}

TEST(CahvoreModel, JacobiansMatchCentralDifferences) {
  for (double L : {1.0, 0.0, 0.34, -0.5}) {
    CahvoreModel m = Hazcam(L);
    // C = 0, so that the origin's differences are not lost in rounding C + s O.
    m.cahv.C.setZero();
    char name[64];
    std::snprintf(name, sizeof name, "CAHVORE L=%.2f", L);
    CheckProjectJacobian(m, name);
    CheckUnprojectJacobian(m, name);
    // The pupil (ray origin) moves with the pixel.
    double worst = 0.0;
    for (const Eigen::Vector2d& px : PixelGrid(1024, 1024, 6)) {
      CameraRay ray;
      UnprojectJacobian Jd, Jo;
      ASSERT_TRUE(m.Unproject(px, &ray, &Jd, &Jo));
      const UnprojectJacobian N = NumericUnproject(m, px, 1e-3, true);
      worst = std::max(worst, (Jo - N).norm() / std::max(N.norm(), 1e-12));
    }
    std::printf("%s origin Jacobian: max relative error %.3g\n", name, worst);
    EXPECT_LT(worst, 1e-6) << name;
  }
}

TEST(CahvoreModel, OnAxisPixelAndPointAreHandled) {
  const CahvoreModel m = Hazcam(0.0);
  // The pixel whose CAHV ray is O: unproject gives O and the pupil at C.
  Eigen::Vector2d axis_px;
  ASSERT_TRUE(CahvModel(m.cahv).Project(m.cahv.C + m.O, &axis_px));
  CameraRay ray;
  ASSERT_TRUE(m.Unproject(axis_px, &ray));
  EXPECT_LT((ray.direction - m.O).norm(), 1e-9);
  Eigen::Vector2d back;
  ProjectJacobian J;
  ASSERT_TRUE(m.Project(m.cahv.C + 5.0 * m.O, &back, &J));
  EXPECT_LT((back - axis_px).norm(), 1e-9);
  EXPECT_TRUE(J.allFinite());
}

TEST(CahvoreModel, OutsideTheDomainIsFalseNotAHang) {
  CahvoreModel m = Hazcam(1.0);
  Eigen::Vector2d px;
  // Perspective: 100 deg off axis is beyond |L| theta < 90 deg.
  const Eigen::Vector3d side = std::cos(1.75) * m.O + std::sin(1.75) * m.O.unitOrthogonal();
  EXPECT_FALSE(m.Project(m.cahv.C + side, &px));
  EXPECT_FALSE(m.Project(m.cahv.C, &px)) << "the centre itself";
  // Strongly non-monotonic distortion: Newton must give up, not loop.
  m.R = Eigen::Vector3d(0, -5.0, 0);
  CameraRay ray;
  EXPECT_FALSE(m.Unproject(Eigen::Vector2d(0, 0), &ray));
  m.R = Eigen::Vector3d(std::nan(""), 0, 0);
  EXPECT_FALSE(m.Unproject(Eigen::Vector2d(3, 3), &ray));
  EXPECT_FALSE(m.Validate().ok());
}

TEST(CahvModel, ValidateNamesTheField) {
  CahvModel m = RotatedNavcam();
  m.A *= 1.01;
  Status s = m.Validate("left");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("left.A"), std::string::npos) << s.message();
  m = RotatedNavcam();
  m.V = -m.V;  // y up: a mirrored image
  EXPECT_FALSE(m.Validate().ok());
  CahvoreModel e = Hazcam(0.2);
  e.linearity = 1.5;
  s = e.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("linearity"), std::string::npos) << s.message();
}

// OpenCV's pinhole + radial distortion, x = fx (1 + k1 r^2 + k2 r^4) X/Z + cx,
// is CAHVOR with O = A and (r0, r1, r2) = (0, k1, k2); a least-squares fit of
// a CAHVOR (hs, vs, hc, vc, r1, r2 and a free tilt of O) from a pinhole start
// to cv::projectPoints over the whole image must find it.
TEST(CahvorModel, FitsOpenCvRadialDistortionWithin005Px) {
  const double fx = 721.5, fy = 719.8, cx = 609.6, cy = 172.9;  // KITTI raw cam-like
  const double k1 = -0.3691, k2 = 0.1968;
  const int W = 1242, Hh = 375;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << k1, k2, 0, 0, 0);
  // Directions whose OpenCV image falls inside the image, at 2..30 m.
  auto sample = [&](int n, std::vector<Eigen::Vector3d>* P, std::vector<Eigen::Vector2d>* px) {
    std::vector<cv::Point3d> obj;
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n; ++j) {
        const double x = -1.05 + 2.1 * i / n, y = -0.38 + 0.76 * j / n;
        const double z = 2.0 + 28.0 * ((i * 7 + j * 13) % 17) / 16.0;
        obj.emplace_back(x * z, y * z, z);
      }
    }
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, img);
    for (std::size_t k = 0; k < obj.size(); ++k) {
      if (img[k].x < 0 || img[k].x > W - 1 || img[k].y < 0 || img[k].y > Hh - 1) continue;
      // Beyond the monotonic range of this polynomial OpenCV folds back.
      const double r2 = (obj[k].x * obj[k].x + obj[k].y * obj[k].y) / (obj[k].z * obj[k].z);
      if (1 + 3 * k1 * r2 + 5 * k2 * r2 * r2 <= 0) continue;
      P->emplace_back(obj[k].x, obj[k].y, obj[k].z);
      px->emplace_back(img[k].x, img[k].y);
    }
  };
  std::vector<Eigen::Vector3d> P;
  std::vector<Eigen::Vector2d> px;
  sample(40, &P, &px);
  ASSERT_GT(P.size(), 800u);
  // Parameters: hs, vs, hc, vc, r1, r2, ox, oy (O = normalize(ox, oy, 1)).
  auto model = [](const Eigen::Matrix<double, 8, 1>& q) {
    CahvorModel m;
    m.cahv.C.setZero();
    m.cahv.A = Eigen::Vector3d::UnitZ();
    m.cahv.H = Eigen::Vector3d(q[0], 0, q[2]);
    m.cahv.V = Eigen::Vector3d(0, q[1], q[3]);
    m.R = Eigen::Vector3d(0, q[4], q[5]);
    m.O = Eigen::Vector3d(q[6], q[7], 1).normalized();
    return m;
  };
  auto residuals = [&](const Eigen::Matrix<double, 8, 1>& q, Eigen::VectorXd* r) {
    const CahvorModel m = model(q);
    r->resize(2 * P.size());
    for (std::size_t k = 0; k < P.size(); ++k) {
      Eigen::Vector2d x;
      if (!m.Project(P[k], &x)) return false;
      r->segment<2>(2 * k) = x - px[k];
    }
    return true;
  };
  Eigen::Matrix<double, 8, 1> q;
  q << 700, 700, 600, 180, 0, 0, 0.01, -0.01;  // a plain pinhole guess
  Eigen::VectorXd r;
  ASSERT_TRUE(residuals(q, &r));
  for (int it = 0; it < 30; ++it) {
    Eigen::MatrixXd J(r.size(), 8);
    for (int k = 0; k < 8; ++k) {
      const double h = 1e-6 * std::max(1.0, std::abs(q[k]));
      Eigen::Matrix<double, 8, 1> a = q, b = q;
      a[k] += h;
      b[k] -= h;
      Eigen::VectorXd ra, rb;
      ASSERT_TRUE(residuals(a, &ra));
      ASSERT_TRUE(residuals(b, &rb));
      J.col(k) = (ra - rb) / (2 * h);
    }
    const Eigen::Matrix<double, 8, 1> step = J.colPivHouseholderQr().solve(-r);
    q += step;
    ASSERT_TRUE(residuals(q, &r));
    if (step.norm() < 1e-12) break;
  }
  // Agreement over a denser, different grid.
  std::vector<Eigen::Vector3d> P2;
  std::vector<Eigen::Vector2d> px2;
  sample(97, &P2, &px2);
  const CahvorModel fit = model(q);
  double worst = 0.0, sum2 = 0.0;
  for (std::size_t k = 0; k < P2.size(); ++k) {
    Eigen::Vector2d x;
    ASSERT_TRUE(fit.Project(P2[k], &x));
    worst = std::max(worst, (x - px2[k]).norm());
    sum2 += (x - px2[k]).squaredNorm();
  }
  std::printf("CAHVOR fit of OpenCV k1 k2: %zu points, rms %.3g px, max %.3g px; "
              "hs %.6f vs %.6f hc %.6f vc %.6f r1 %.6f r2 %.6f O tilt %.2g %.2g\n",
              P2.size(), std::sqrt(sum2 / P2.size()), worst, q[0], q[1], q[2], q[3], q[4], q[5],
              q[6], q[7]);
  EXPECT_LT(worst, 0.05);
  EXPECT_NEAR(q[4], k1, 1e-6);
  EXPECT_NEAR(q[5], k2, 1e-6);
}

}  // namespace
}  // namespace vo
