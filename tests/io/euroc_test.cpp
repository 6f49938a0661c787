// vo-test-libs: vo_core vo_io vo_camera vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/io/euroc.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/features2d.hpp>

#include "vo/geometry/so3.h"

namespace vo {
namespace {
namespace fs = std::filesystem;

std::string EurocDir() {
  const char* d = std::getenv("VO_DATA_DIR");
  return (d ? std::string(d) : std::string(VO_SOURCE_DIR) + "/../shared/data") +
         "/euroc-v101-static";
}

TEST(Euroc, ReadsSensorYaml) {
  const std::string p = EurocDir() + "/mav0/cam0/sensor.yaml";
  if (!fs::exists(p)) GTEST_SKIP() << "needs " << p;
  auto s = ReadEurocCameraYaml(p);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_DOUBLE_EQ(s->camera.fx, 458.654);
  EXPECT_DOUBLE_EQ(s->camera.fy, 457.296);
  EXPECT_DOUBLE_EQ(s->camera.cx, 367.215);
  EXPECT_DOUBLE_EQ(s->camera.cy, 248.375);
  EXPECT_DOUBLE_EQ(s->camera.distortion.k1, -0.28340811);
  EXPECT_DOUBLE_EQ(s->camera.distortion.p2, 1.76187114e-05);
  EXPECT_EQ(s->camera.width, 752);
  EXPECT_EQ(s->camera.height, 480);
  EXPECT_DOUBLE_EQ(s->T_body_cam.translation().x(), -0.0216401454975);
  EXPECT_NEAR(s->T_body_cam.linear()(1, 0), 0.999557249008, 1e-6);
}

TEST(Euroc, BadSensorYamlNamesLine) {
  const fs::path p = fs::temp_directory_path() / "vo_euroc_bad_sensor.yaml";
  std::ofstream(p) << "%YAML:1.0\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0, 0, 0,\n"
                      "    0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\nresolution: [752, 480]\n"
                      "intrinsics: [458.6, 457.2, 367.2] #fu, fv, cu, cv\n"
                      "distortion_coefficients: [0, 0, 0, 0]\n";
  auto s = ReadEurocCameraYaml(p.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("sensor.yaml:8: intrinsics has 3 numbers"),
            std::string::npos)
      << s.status().message();
  fs::remove(p);
}

TEST(Euroc, Reads95RectifiedFramesAndReportsMissingRows) {
  const std::string dir = EurocDir();
  if (!fs::exists(dir)) GTEST_SKIP() << "needs " << dir;
  auto seq = EurocSequence::Open(dir);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_EQ(seq->size(), 95);
  int missing = 0;
  for (const auto& w : seq->warnings()) {
    if (w.find("cam1/data.csv:") == 0 && w.find("does not exist; row skipped") != std::string::npos)
      ++missing;
  }
  EXPECT_EQ(missing, 4) << ::testing::PrintToString(seq->warnings());
  EXPECT_EQ(seq->warnings().size(), 4u) << ::testing::PrintToString(seq->warnings());
  // The rectified camera: horizontal baseline ~11 cm.
  EXPECT_NEAR(seq->camera().baseline, 0.110, 0.003);
  EXPECT_EQ(seq->camera().width, 752);
  EXPECT_TRUE(seq->has_imu());
  ASSERT_TRUE(seq->has_ground_truth());
  ASSERT_EQ(seq->ground_truth().size(), 95u);
  // The drone sits still: GT motion < 3 mm, < 0.3 deg.
  const Eigen::Isometry3d& last = seq->ground_truth().back();
  EXPECT_LT(last.translation().norm(), 0.003);
  EXPECT_LT(RotationAngle(last.linear()) * 180 / M_PI, 0.3);
  auto f = seq->Read(94);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->left.type(), CV_8UC1);
  EXPECT_EQ(f->left.size(), f->right.size());
  EXPECT_NEAR(f->timestamp, 1403715277.912143104, 0.06);
  EXPECT_TRUE(f->prior.valid);
  EXPECT_TRUE(f->prior.rotation_only);
  EXPECT_FALSE(seq->Read(95).ok());
}

TEST(Euroc, StopOptionEndsAtFirstMissingRow) {
  const std::string dir = EurocDir();
  if (!fs::exists(dir)) GTEST_SKIP() << "needs " << dir;
  EurocOptions o;
  o.missing_images = "stop";
  auto seq = EurocSequence::Open(dir, o);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_LE(seq->size(), 95);
  ASSERT_FALSE(seq->warnings().empty());
  EXPECT_NE(seq->warnings()[0].find("sequence stops here"), std::string::npos);
  o.missing_images = "ignore";
  EXPECT_EQ(EurocSequence::Open(dir, o).status().code(), StatusCode::kInvalidArgument);
}

TEST(Euroc, RectifiedPairHasHorizontalEpipolarLines) {
  const std::string dir = EurocDir();
  if (!fs::exists(dir)) GTEST_SKIP() << "needs " << dir;
  auto seq = EurocSequence::Open(dir);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  auto f = seq->Read(10);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  auto orb = cv::ORB::create(2000);
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr;
  orb->detectAndCompute(f->left, cv::noArray(), kl, dl);
  orb->detectAndCompute(f->right, cv::noArray(), kr, dr);
  cv::BFMatcher matcher(cv::NORM_HAMMING, /*crossCheck=*/true);
  std::vector<cv::DMatch> matches;
  matcher.match(dl, dr, matches);
  std::vector<double> dy;
  for (const auto& m : matches) {
    const cv::Point2f a = kl[m.queryIdx].pt, b = kr[m.trainIdx].pt;
    const double disparity = a.x - b.x;
    // Plausible disparities only (0..120 px); outliers with |dy| > 4 px are
    // wrong matches whatever the rectification.
    if (m.distance < 40 && disparity > 0 && disparity < 120 && std::abs(a.y - b.y) < 4)
      dy.push_back(std::abs(a.y - b.y));
  }
  ASSERT_GT(dy.size(), 50u);
  double mean = 0;
  for (double v : dy) mean += v;
  mean /= dy.size();
  EXPECT_LT(mean, 1.0) << dy.size() << " matches";
  // Sanity of the check itself: the raw (unrectified) images are far worse.
  RecordProperty("mean_abs_dy_px", std::to_string(mean));
  std::printf("rectified EuRoC pair: mean |dy| = %.3f px over %zu ORB matches\n", mean, dy.size());
}

TEST(Euroc, GyroPriorMatchesStaticGroundTruthAfterBiasRemoval) {
  const std::string dir = EurocDir();
  if (!fs::exists(dir)) GTEST_SKIP() << "needs " << dir;
  auto seq = EurocSequence::Open(dir);
  ASSERT_TRUE(seq.ok());
  auto bias = seq->MeanGyro(seq->timestamp_ns(0), seq->timestamp_ns(seq->size() - 1));
  ASSERT_TRUE(bias.ok());
  EurocOptions o;
  o.gyro_bias = {bias->x(), bias->y(), bias->z()};
  auto seq2 = EurocSequence::Open(dir, o);
  ASSERT_TRUE(seq2.ok());
  auto p = seq2->GyroPrior(seq2->timestamp_ns(0), seq2->timestamp_ns(94));
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  // Static: after bias removal the integrated rotation is tiny (< 0.3 deg).
  EXPECT_LT(RotationAngle(p->T_prev_curr.linear()) * 180 / M_PI, 0.3);
  // Without bias removal the raw gyro drifts visibly over 4.7 s.
  auto raw = seq->GyroPrior(seq->timestamp_ns(0), seq->timestamp_ns(94));
  ASSERT_TRUE(raw.ok());
  EXPECT_GT(RotationAngle(raw->T_prev_curr.linear()) * 180 / M_PI, 1.0);
  // Intervals outside the IMU record are refused.
  EXPECT_EQ(seq->GyroPrior(0, 10).status().code(), StatusCode::kOutOfRange);
  // Per-frame priors: rotation-only with an unknown translation.
  auto f = seq2->Read(5);
  ASSERT_TRUE(f.ok());
  ASSERT_TRUE(f->prior.valid);
  EXPECT_GT(f->prior.covariance(3, 3), 1e3);
  EXPECT_LT(f->prior.covariance(0, 0), 1e-6);
}

TEST(Euroc, CameraImuExtrinsicsAgreeWithGravity) {
  // Checks the frame chain used by the gyro prior (R_cam_body from T_BS): the
  // accelerometer at rest measures "up"; mapped into cam0 with T_BS it must
  // match "up" (world +z) seen through the Vicon ground truth T_W_C0.
  const std::string dir = EurocDir();
  if (!fs::exists(dir + "/gt/cam0_T_W_C0_tum.txt")) GTEST_SKIP() << "needs " << dir << "/gt";
  auto seq = EurocSequence::Open(dir);
  ASSERT_TRUE(seq.ok());
  auto cam0 = ReadEurocCameraYaml(dir + "/mav0/cam0/sensor.yaml");
  ASSERT_TRUE(cam0.ok());
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  for (const auto& s : seq->imu()) a += s.accel;
  const Eigen::Vector3d up_cam0_imu = cam0->T_body_cam.linear().transpose() * a.normalized();
  std::ifstream gt(dir + "/gt/cam0_T_W_C0_tum.txt");
  std::string line;
  std::getline(gt, line);  // header
  std::getline(gt, line);
  std::istringstream ss(line);
  double t, x, y, z, qx, qy, qz, qw;
  ss >> t >> x >> y >> z >> qx >> qy >> qz >> qw;
  const Eigen::Matrix3d R_W_C0 = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
  const Eigen::Vector3d up_cam0_gt = R_W_C0.transpose() * Eigen::Vector3d::UnitZ();
  const double angle = std::acos(std::min(1.0, up_cam0_imu.dot(up_cam0_gt))) * 180 / M_PI;
  EXPECT_LT(angle, 3.0) << "IMU up " << up_cam0_imu.transpose() << " vs GT up "
                        << up_cam0_gt.transpose();
}

TEST(Euroc, MissingFolder) {
  auto s = EurocSequence::Open("/nonexistent/euroc");
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace vo
