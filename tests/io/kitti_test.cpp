// vo-test-libs: vo_core vo_io vo_camera vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/io/kitti.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "support/data_dir.h"
#include "vo/camera/cahv_rectifier.h"
#include "vo/io/cahv_file.h"

namespace vo {
namespace {
namespace fs = std::filesystem;

std::string DataDir() { return testing::SharedDataDir(); }

TEST(KittiRealData, Sequence06) {
  const std::string dir = DataDir() + "/kitti-06-000-050";
  if (!fs::exists(dir)) GTEST_SKIP() << "needs " << dir;
  auto seq = KittiSequence::Open(dir);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_EQ(seq->size(), 51);
  const StereoCamera& c = seq->camera();
  EXPECT_DOUBLE_EQ(c.fx, 707.0912);
  EXPECT_DOUBLE_EQ(c.fy, 707.0912);
  EXPECT_DOUBLE_EQ(c.cx, 601.8873);
  EXPECT_DOUBLE_EQ(c.cy, 183.1104);
  EXPECT_NEAR(c.baseline, 379.8145 / 707.0912, 1e-12);
  EXPECT_EQ(c.width, 1226);
  EXPECT_EQ(c.height, 370);
  ASSERT_TRUE(seq->has_ground_truth());
  ASSERT_EQ(seq->ground_truth().size(), 51u);
  EXPECT_LT((seq->ground_truth()[0].matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-6);
  EXPECT_NEAR(seq->ground_truth()[1].translation().z(), 1.198998, 1e-5);
  EXPECT_NEAR(seq->timestamps()[1], 1.044989e-01, 1e-9);
  for (int i : {0, 25, 50}) {
    auto f = seq->Read(i);
    ASSERT_TRUE(f.ok()) << f.status().ToString();
    EXPECT_EQ(f->left.type(), CV_8UC1);
    EXPECT_EQ(f->left.cols, 1226);
    EXPECT_EQ(f->right.rows, 370);
    EXPECT_EQ(f->index, i);
  }
  EXPECT_FALSE(seq->Read(51).ok());
  EXPECT_FALSE(seq->Read(-1).ok());
}

TEST(KittiRealData, RawDriveWithoutPoses) {
  const std::string dir = DataDir() + "/kitti-raw-0926-0001";
  if (!fs::exists(dir)) GTEST_SKIP() << "needs " << dir;
  auto seq = KittiSequence::Open(dir);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_EQ(seq->size(), 108);
  EXPECT_FALSE(seq->has_ground_truth());
  EXPECT_EQ(seq->camera().width, 1242);
  EXPECT_EQ(seq->camera().height, 375);
  EXPECT_DOUBLE_EQ(seq->camera().fx, 721.5377);
  EXPECT_NEAR(seq->camera().baseline, 387.5744 / 721.5377, 1e-12);
  auto f = seq->Read(107);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->right.cols, 1242);
}

TEST(KittiRealData, FrameSelectionRebasesGroundTruth) {
  const std::string dir = DataDir() + "/kitti-06-000-050";
  if (!fs::exists(dir)) GTEST_SKIP() << "needs " << dir;
  KittiOptions o;
  o.first = 10;
  o.last = 20;
  o.step = 5;
  auto seq = KittiSequence::Open(dir, o);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  ASSERT_EQ(seq->size(), 3);
  EXPECT_EQ(seq->frame_number(2), 20);
  EXPECT_LT((seq->ground_truth()[0].matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-9);
  // ~1.2 m per frame forward: 5 frames ≈ 6 m.
  EXPECT_GT(seq->ground_truth()[1].translation().z(), 4.0);
  o.last = 60;
  EXPECT_EQ(KittiSequence::Open(dir, o).status().code(), StatusCode::kOutOfRange);
  o.step = 0;
  EXPECT_EQ(KittiSequence::Open(dir, o).status().code(), StatusCode::kInvalidArgument);
}

// --- synthetic bad inputs ---------------------------------------------------

class KittiBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vo_kitti_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "image_0");
    fs::create_directories(dir_ / "image_1");
    WriteCalib("P0: 50 0 32 0 0 50 24 0 0 0 1 0\nP1: 50 0 32 -6 0 50 24 0 0 0 1 0\n");
    for (int i = 0; i < 3; ++i) WriteFrame(i, cv::Size(64, 48));
  }
  void TearDown() override { fs::remove_all(dir_); }
  void WriteCalib(const std::string& text) { std::ofstream(dir_ / "calib.txt") << text; }
  std::string Name(int i) {
    char b[16];
    std::snprintf(b, sizeof(b), "%06d.png", i);
    return b;
  }
  void WriteFrame(int i, cv::Size size, cv::Size right_size = {}) {
    cv::Mat img(size, CV_8UC1);
    cv::randu(img, 0, 255);
    cv::imwrite((dir_ / "image_0" / Name(i)).string(), img);
    cv::Mat r(right_size.area() ? right_size : size, CV_8UC1);
    cv::randu(r, 0, 255);
    cv::imwrite((dir_ / "image_1" / Name(i)).string(), r);
  }
  fs::path dir_;
};

TEST_F(KittiBadInput, GoodSyntheticSequenceOpens) {
  auto seq = KittiSequence::Open(dir_.string());
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_EQ(seq->size(), 3);
  EXPECT_DOUBLE_EQ(seq->camera().baseline, 0.12);
  EXPECT_FALSE(seq->has_ground_truth());
  EXPECT_TRUE(seq->Read(2).ok());
}

TEST_F(KittiBadInput, MissingFolder) {
  auto s = KittiSequence::Open((dir_ / "nope").string());
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
  EXPECT_NE(s.status().message().find("nope"), std::string::npos);
}

TEST_F(KittiBadInput, MissingCalib) {
  fs::remove(dir_ / "calib.txt");
  auto s = KittiSequence::Open(dir_.string());
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
  EXPECT_NE(s.status().message().find("calib.txt"), std::string::npos);
}

TEST_F(KittiBadInput, MalformedCalibLineNamesTheLine) {
  WriteCalib("P0: 50 0 32 0 0 50 24 0 0 0 1 0\nP1: 50 0 32 -6 0 50 24 0 0 0 1\n");
  auto s = KittiSequence::Open(dir_.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("calib.txt:2:"), std::string::npos) << s.status().message();
  EXPECT_NE(s.status().message().find("11 numbers"), std::string::npos) << s.status().message();
  WriteCalib("P0: 50 0 32 0 0 50 24 0 0 0 1 0\nP1: 50 0 32O -6 0 50 24 0 0 0 1 0\n");
  s = KittiSequence::Open(dir_.string());
  EXPECT_NE(s.status().message().find("calib.txt:2:"), std::string::npos) << s.status().message();
  EXPECT_NE(s.status().message().find("32O"), std::string::npos) << s.status().message();
}

TEST_F(KittiBadInput, NonFiniteCalib) {
  WriteCalib("P0: 50 0 nan 0 0 50 24 0 0 0 1 0\nP1: 50 0 32 -6 0 50 24 0 0 0 1 0\n");
  auto s = KittiSequence::Open(dir_.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("calib.txt:1:"), std::string::npos) << s.status().message();
  EXPECT_NE(s.status().message().find("not finite"), std::string::npos) << s.status().message();
}

TEST_F(KittiBadInput, WrongSignP1) {
  WriteCalib("P0: 50 0 32 0 0 50 24 0 0 0 1 0\nP1: 50 0 32 6 0 50 24 0 0 0 1 0\n");
  auto s = KittiSequence::Open(dir_.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("calib.txt:2:"), std::string::npos);
  EXPECT_NE(s.status().message().find("wrong sign"), std::string::npos) << s.status().message();
}

TEST_F(KittiBadInput, BaselineInMillimetres) {
  WriteCalib("P0: 50 0 32 0 0 50 24 0 0 0 1 0\nP1: 50 0 32 -6000 0 50 24 0 0 0 1 0\n");
  auto s = KittiSequence::Open(dir_.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("120 m"), std::string::npos) << s.status().message();
}

TEST_F(KittiBadInput, MissingP1) {
  WriteCalib("P0: 50 0 32 0 0 50 24 0 0 0 1 0\n");
  auto s = KittiSequence::Open(dir_.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("P1"), std::string::npos);
}

TEST_F(KittiBadInput, TruncatedPng) {
  const fs::path p = dir_ / "image_1" / Name(1);
  const auto size = fs::file_size(p);
  fs::resize_file(p, size / 2);
  auto seq = KittiSequence::Open(dir_.string());
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_TRUE(seq->Read(0).ok());
  auto f = seq->Read(1);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(f.status().message().find(p.string()), std::string::npos) << f.status().message();
  EXPECT_NE(f.status().message().find("truncated"), std::string::npos);
}

TEST_F(KittiBadInput, GarbageImage) {
  std::ofstream(dir_ / "image_0" / Name(2)) << "this is not an image";
  auto seq = KittiSequence::Open(dir_.string());
  ASSERT_TRUE(seq.ok());
  auto f = seq->Read(2);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find(Name(2)), std::string::npos);
}

TEST_F(KittiBadInput, LeftRightSizeMismatch) {
  WriteFrame(1, cv::Size(64, 48), cv::Size(60, 48));
  auto seq = KittiSequence::Open(dir_.string());
  ASSERT_TRUE(seq.ok());
  auto f = seq->Read(1);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("image_1"), std::string::npos) << f.status().message();
  EXPECT_NE(f.status().message().find("60x48"), std::string::npos);
}

TEST_F(KittiBadInput, SizeChangesMidSequence) {
  WriteFrame(2, cv::Size(80, 48));
  auto seq = KittiSequence::Open(dir_.string());
  ASSERT_TRUE(seq.ok());
  auto f = seq->Read(2);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("image_0/" + Name(2)), std::string::npos)
      << f.status().message();
}

TEST_F(KittiBadInput, SixteenBitRefusedColourConverted) {
  cv::Mat img16(48, 64, CV_16UC1, cv::Scalar(1000));
  cv::imwrite((dir_ / "image_0" / Name(1)).string(), img16);
  cv::Mat colour(48, 64, CV_8UC3, cv::Scalar(10, 100, 200));
  cv::imwrite((dir_ / "image_1" / Name(2)).string(), colour);
  auto seq = KittiSequence::Open(dir_.string());
  ASSERT_TRUE(seq.ok());
  auto f = seq->Read(1);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("16-bit"), std::string::npos) << f.status().message();
  auto g = seq->Read(2);
  ASSERT_TRUE(g.ok()) << g.status().ToString();
  EXPECT_EQ(g->right.type(), CV_8UC1);
  EXPECT_NEAR(g->right.at<uchar>(0, 0), 0.114 * 10 + 0.587 * 100 + 0.299 * 200, 1.0);
}

TEST_F(KittiBadInput, MissingRightImageAndGap) {
  fs::remove(dir_ / "image_1" / Name(1));
  auto s = KittiSequence::Open(dir_.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("image_1/" + Name(1)), std::string::npos);
  WriteFrame(1, cv::Size(64, 48));
  fs::remove(dir_ / "image_0" / Name(1));
  s = KittiSequence::Open(dir_.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("image_0/" + Name(1)), std::string::npos);
}

TEST_F(KittiBadInput, PosesLineCountAndMalformedPose) {
  std::ofstream(dir_ / "poses.txt") << "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0\n";
  auto s = KittiSequence::Open(dir_.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("2 poses for 3 frames"), std::string::npos)
      << s.status().message();
  std::ofstream(dir_ / "poses.txt")
      << "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n1 0 0 0 0 1 0 0 0 0 1 0\n";
  s = KittiSequence::Open(dir_.string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("poses.txt:2:"), std::string::npos) << s.status().message();
}

TEST(KittiCalib, WriteReadRoundTrip) {
  StereoCamera c;
  c.fx = 718.856;
  c.fy = 718.0;
  c.cx = 607.1928;
  c.cy = 185.2157;
  c.baseline = 0.5372;
  c.width = 1241;
  c.height = 376;
  const std::string p = (fs::temp_directory_path() / "vo_kitti_calib_rt.txt").string();
  ASSERT_TRUE(WriteKittiCalib(p, c).ok());
  auto r = ReadKittiCalib(p);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_NEAR(r->fx, c.fx, 1e-9);
  EXPECT_NEAR(r->fy, c.fy, 1e-9);
  EXPECT_NEAR(r->cx, c.cx, 1e-9);
  EXPECT_NEAR(r->baseline, c.baseline, 1e-12);
  fs::remove(p);
}

// --- raw images through CAHV-family models (issue 15) -------------------------

// A 64x48 CAHVOR yawed by 3 deg (A tilted towards +x), at x = `x`.
CahvFamilyModel YawedCahvor(double x) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(3.0 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  CahvorModel m;
  m.cahv.C = Eigen::Vector3d(x, 0, 0);
  m.cahv.A = R.col(2);
  m.cahv.H = 50.0 * R.col(0) + 32.0 * R.col(2);
  m.cahv.V = 50.0 * R.col(1) + 24.0 * R.col(2);
  m.cahv.width = 64;
  m.cahv.height = 48;
  m.O = m.cahv.A;
  m.R = Eigen::Vector3d(0, -0.05, 0);
  return CahvFamilyModel{m};
}

TEST_F(KittiBadInput, RawImagesThroughCahvModelsNeedNoCalibAndAreRectified) {
  fs::remove(dir_ / "calib.txt");
  ASSERT_TRUE(WriteCahvModelFile((dir_ / "left.cahvor").string(), YawedCahvor(0)).ok());
  ASSERT_TRUE(WriteCahvModelFile((dir_ / "right.cahvor").string(), YawedCahvor(0.12)).ok());
  // The raw left camera moves 1 m along its own axis per frame.
  {
    std::ofstream poses(dir_ / "poses.txt");
    for (int i = 0; i < 3; ++i) poses << "1 0 0 0 0 1 0 0 0 0 1 " << i << "\n";
  }
  auto seq = KittiSequence::OpenWithCahvModels(dir_.string(), {}, (dir_ / "left.cahvor").string(),
                                               (dir_ / "right.cahvor").string());
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  auto rect = CahvStereoRectifier::Create(YawedCahvor(0), YawedCahvor(0.12));
  ASSERT_TRUE(rect.ok());
  EXPECT_EQ(seq->camera().fx, rect->camera().fx);
  EXPECT_DOUBLE_EQ(seq->camera().baseline, 0.12);
  auto f = seq->Read(1);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(f->left.cols, seq->camera().width);
  // Ground truth in the rectified left frame: the raw axis seen from it.
  const Eigen::Vector3d t = seq->ground_truth()[2].translation();
  const Eigen::Vector3d want = rect->R_rectleft_rawleft() * Eigen::Vector3d(0, 0, 2);
  EXPECT_LT((t - want).norm(), 1e-9) << t.transpose();
  EXPECT_GT(std::abs(want.x()), 0.05) << "the test needs a raw frame that is not the rectified one";
}

TEST_F(KittiBadInput, RawImagesOfTheWrongSizeForTheModelsAreRefused) {
  CahvFamilyModel big = YawedCahvor(0);
  std::get<CahvorModel>(big.model).cahv.width = 80;
  CahvFamilyModel big_right = YawedCahvor(0.12);
  std::get<CahvorModel>(big_right.model).cahv.width = 80;
  ASSERT_TRUE(WriteCahvModelFile((dir_ / "left.cahvor").string(), big).ok());
  ASSERT_TRUE(WriteCahvModelFile((dir_ / "right.cahvor").string(), big_right).ok());
  auto seq = KittiSequence::OpenWithCahvModels(dir_.string(), {}, (dir_ / "left.cahvor").string(),
                                               (dir_ / "right.cahvor").string());
  ASSERT_FALSE(seq.ok());
  EXPECT_NE(seq.status().message().find("Dimensions 80x48"), std::string::npos)
      << seq.status().message();
  auto bad = KittiSequence::OpenWithCahvModels(dir_.string(), {}, (dir_ / "none.cahvor").string(),
                                               (dir_ / "right.cahvor").string());
  EXPECT_EQ(bad.status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace vo
