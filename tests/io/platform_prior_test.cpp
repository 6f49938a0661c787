// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Issue 15: the platform prior's frame change and its covariance.
#include "vo/io/platform_prior.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "vo/geometry/so3.h"
#include "vo/io/trajectory.h"

namespace vo {
namespace {

Eigen::Isometry3d Pose(double yaw, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = t;
  return T;
}

// A camera pitched down 20 deg, 0.3 m ahead of and 1.4 m above the
// platform's origin (the rover's navcam).
Eigen::Isometry3d Navcam() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(-20 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0, -1.4, 0.3);
  return X;
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string p = ::testing::TempDir() + "/" + name;
  std::ofstream(p) << text;
  return p;
}

TEST(PlatformPrior, IdentityFrameGivesThePlatformMotionAndTheStatedSigma) {
  PlatformPriorOptions o;
  o.translation_sigma_fraction = 0.25;
  o.translation_sigma_floor_m = 0.01;
  o.rotation_sigma_deg = 0.5;
  auto p = PlatformPrior::Create({Pose(0, {0, 0, 0}), Pose(0.1, {0, 0, 0.4}), Pose(0.1, {0, 0, 0.4})},
                                 Eigen::Isometry3d::Identity(), o);
  ASSERT_TRUE(p.ok()) << p.status().message();
  auto m = p->CameraMotion(0, 1);
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m->valid);
  EXPECT_FALSE(m->rotation_only);
  EXPECT_TRUE(m->T_prev_curr.isApprox(Pose(0.1, {0, 0, 0.4}), 1e-12));
  const double st = 0.25 * 0.4 + 0.01, sr = 0.5 * M_PI / 180;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(m->covariance(k, k), sr * sr, 1e-15);
    EXPECT_NEAR(m->covariance(3 + k, 3 + k), st * st, 1e-15);
  }
  // Standing still: the floor only.
  auto still = p->CameraMotion(1, 2);
  ASSERT_TRUE(still.ok());
  EXPECT_NEAR(still->covariance(3, 3), 0.01 * 0.01, 1e-15);
  // Two frames apart: the rotation sigma grows with the square root.
  auto two = p->CameraMotion(0, 2);
  ASSERT_TRUE(two.ok());
  EXPECT_NEAR(two->covariance(0, 0), 2 * sr * sr, 1e-15);
}

TEST(PlatformPrior, CameraFrameMotionAndCovarianceFollowTheExtrinsics) {
  const Eigen::Isometry3d X = Navcam();
  const Eigen::Isometry3d P1 = Pose(0.15, {0.02, 0.0, 0.08});
  auto p = PlatformPrior::Create({Eigen::Isometry3d::Identity(), P1}, X);
  ASSERT_TRUE(p.ok());
  auto m = p->CameraMotion(0, 1);
  ASSERT_TRUE(m.ok());
  // The camera's motion from first principles: its pose in the platform's
  // start frame at both frames.
  const Eigen::Isometry3d C0 = X, C1 = P1 * X;
  EXPECT_TRUE(m->T_prev_curr.isApprox(C0.inverse() * C1, 1e-12));
  EXPECT_TRUE(p->CameraPose(0, 1).isApprox(C0.inverse() * C1, 1e-12));
  // The covariance maps a platform perturbation d (P1 Exp(d)) to the camera
  // perturbation it causes: check with finite perturbations, each axis.
  const PlatformPriorOptions o;
  const double st = o.translation_sigma_fraction * P1.translation().norm() + o.translation_sigma_floor_m;
  const double sr = o.rotation_sigma_deg * M_PI / 180;
  Matrix6d expected = Matrix6d::Zero();
  for (int k = 0; k < 6; ++k) {
    Vector6d d = Vector6d::Zero();
    d(k) = 1e-6;
    const Eigen::Isometry3d C1p = ApplyRightPerturbation(P1, d) * X;
    const Vector6d e = RightPerturbationError(m->T_prev_curr, C0.inverse() * C1p) / 1e-6;
    const double s = k < 3 ? sr : st;
    expected += s * s * e * e.transpose();
  }
  EXPECT_LT((m->covariance - expected).norm(), 1e-6 * expected.norm()) << m->covariance << "\n\n"
                                                                        << expected;
  // The rotation's uncertainty moves the camera through the 1.43 m lever
  // arm: more translation variance than the platform's own.
  const double translation_trace = m->covariance.bottomRightCorner<3, 3>().trace();
  EXPECT_GT(translation_trace, 3 * st * st + 1e-6);
}

TEST(PlatformPrior, OpenReadsBothFilesAndRefusesBadOnes) {
  const std::string poses = WriteFile("prior_ok.txt",
                                      "1 0 0 0 0 1 0 0 0 0 1 0\n"
                                      "1 0 0 0 0 1 0 0 0 0 1 0.5\n");
  const std::string frame = WriteFile("prior_frame_ok.txt", "# T_platform_camera\n1 0 0 0.1 0 1 0 0 0 0 1 0\n");
  auto p = PlatformPrior::Open(poses, frame);
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(p->size(), 2);
  EXPECT_NEAR(p->T_platform_camera().translation().x(), 0.1, 1e-15);
  auto m = p->CameraMotion(0, 1);
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(m->T_prev_curr.translation().z(), 0.5, 1e-15);
  // Beyond the file: the frame named.
  auto out = p->CameraMotion(1, 2);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(out.status().message().find("frame 2"), std::string::npos) << out.status().message();

  const std::string bad = WriteFile("prior_bad.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0\n");
  auto b = PlatformPrior::Open(bad, "");
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("prior_bad.txt:2"), std::string::npos) << b.status().message();

  const std::string two = WriteFile("prior_frame_two.txt",
                                    "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0\n");
  auto f = PlatformPrior::Open(poses, two);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("expected exactly one"), std::string::npos)
      << f.status().message();

  const std::string empty = WriteFile("prior_empty.txt", "# nothing\n");
  EXPECT_FALSE(PlatformPrior::Open(empty, "").ok());
  EXPECT_EQ(PlatformPrior::Open(::testing::TempDir() + "/no_such_prior.txt", "").status().code(),
            StatusCode::kNotFound);
}

TEST(PlatformPrior, OptionsAreValidated) {
  PlatformPriorOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.rotation_sigma_deg = 0;
  auto p = PlatformPrior::Create({Eigen::Isometry3d::Identity()}, Eigen::Isometry3d::Identity(), o);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find("rotation_sigma_deg"), std::string::npos) << p.status().message();
  o = PlatformPriorOptions();
  o.translation_sigma_floor_m = -1;
  EXPECT_FALSE(o.Validate().ok());
  o = PlatformPriorOptions();
  o.translation_sigma_fraction = std::nan("");
  EXPECT_FALSE(o.Validate().ok());
  EXPECT_FALSE(PlatformPrior::Create({}, Eigen::Isometry3d::Identity()).ok());
  Eigen::Isometry3d nan = Eigen::Isometry3d::Identity();
  nan.translation().x() = std::nan("");
  EXPECT_FALSE(PlatformPrior::Create({nan}, Eigen::Isometry3d::Identity()).ok());
}

}  // namespace
}  // namespace vo
