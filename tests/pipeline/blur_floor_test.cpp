// vo-test-libs: vo_objects
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The pixel-covariance floor of a frame pair whose sharpness differs
// (src/pipeline/blur_floor.h, PipelineOptions::blur_floor): the per-axis
// sharpness it compares (detector/blur_measure.h MeasureAxisSharpness), the
// floor it derives, and how the floor enters a stereo feature
// (pipeline/observation_shift.h AddCommonShiftCovariance).
#include "pipeline/blur_floor.h"

#include <cstdio>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "pipeline/observation_shift.h"
#include "support/cameras.h"
#include "vo/sim/trajectories.h"
#include "vo/sim/world.h"

namespace vo {
namespace internal {
namespace {

// The first frame of the room sequence at 1 DN (the StreamFaults world).
cv::Mat RoomImage() {
  auto sc = sim::MakeScenario("forward", 2, 1);
  EXPECT_TRUE(sc.ok()) << sc.status().ToString();
  if (!sc.ok()) return cv::Mat();
  sim::RenderOptions ro;
  ro.noise_sigma = 1.0;
  StereoFrame f;
  EXPECT_TRUE(sim::RenderStereo(*sc->world, sc->camera, sc->T_world_cam[0], ro, 1, &f).ok());
  return f.left;
}

TEST(AxisSharpness, AGainChangeCancels) {
  const cv::Mat img = RoomImage();
  ASSERT_FALSE(img.empty());
  cv::Mat dim;
  img.convertTo(dim, CV_8U, 0.8, 0.0);
  const AxisSharpness a = MeasureAxisSharpness(img), b = MeasureAxisSharpness(dim);
  ASSERT_GT(a.x, 0.0);
  ASSERT_GT(a.y, 0.0);
  EXPECT_NEAR(b.x / a.x, 1.0, 0.05);
  EXPECT_NEAR(b.y / a.y, 1.0, 0.05);
}

TEST(AxisSharpness, HorizontalBlurLowersOnlyTheXAxis) {
  const cv::Mat img = RoomImage();
  ASSERT_FALSE(img.empty());
  cv::Mat blurred;
  const cv::Mat k = cv::Mat::ones(1, 15, CV_32F) / 15.0f;
  cv::filter2D(img, blurred, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  const AxisSharpness a = MeasureAxisSharpness(img), b = MeasureAxisSharpness(blurred);
  // The box smooths the y differences along x too (their fine detail), but
  // far less. Measured on this frame: x 9.4x lower, y 1.86x lower.
  std::printf("x ratio %.2f, y ratio %.2f\n", a.x / b.x, a.y / b.y);
  EXPECT_GT(a.x / b.x, 5.0);
  EXPECT_GT(a.x / b.x, 3.0 * (a.y / b.y));
}

TEST(AxisSharpness, DegenerateImagesMeasureZero) {
  EXPECT_EQ(MeasureAxisSharpness(cv::Mat()).x, 0.0);
  EXPECT_EQ(MeasureAxisSharpness(cv::Mat(2, 2, CV_8UC1, cv::Scalar(9))).y, 0.0);
  const AxisSharpness flat = MeasureAxisSharpness(cv::Mat(64, 64, CV_8UC1, cv::Scalar(128)));
  EXPECT_EQ(flat.x, 0.0);
  EXPECT_EQ(flat.y, 0.0);
  EXPECT_EQ(MeasureAxisSharpness(cv::Mat(64, 64, CV_32F, cv::Scalar(1))).x, 0.0);
}

TEST(BlurFloor, NothingBelowARatioOfTwo) {
  const AxisSharpness a{1.0, 1.0}, b{0.55, 1.9};  // ratios 1.82 and 1.9
  EXPECT_TRUE(BlurFloorSigma(a, b, 0.7).isZero());
  EXPECT_TRUE(BlurFloorSigma(b, a, 0.7).isZero());
}

TEST(BlurFloor, GainTimesRatioAboveOneEitherWay) {
  const AxisSharpness sharp{1.0, 1.0}, blurred{0.25, 0.9};  // x ratio 4, y 1.11
  const Eigen::Vector2d f = BlurFloorSigma(sharp, blurred, 0.7);
  EXPECT_DOUBLE_EQ(f.x(), 0.7 * 3.0);
  EXPECT_EQ(f.y(), 0.0);
  EXPECT_EQ(BlurFloorSigma(blurred, sharp, 0.7), f);  // blurred -> sharp errs alike
}

TEST(BlurFloor, CappedWhenOneImageHasNoGradientAndOffAtZeroGain) {
  const AxisSharpness sharp{1.0, 1.0}, none{0.0, 0.0}, tiny{1e-9, 1e-9};
  EXPECT_DOUBLE_EQ(BlurFloorSigma(sharp, none, 0.5).x(), 0.5 * 19.0);
  EXPECT_DOUBLE_EQ(BlurFloorSigma(sharp, tiny, 0.5).y(), 0.5 * 19.0);
  EXPECT_TRUE(BlurFloorSigma(none, none, 0.5).isZero());
  EXPECT_TRUE(BlurFloorSigma(sharp, none, 0.0).isZero());
}

TEST(BlurFloor, EntersBothPixelsAndThePointSideways) {
  const StereoCamera cam = testing::Kitti06Camera();
  StereoFeature q;
  q.p_cam = Eigen::Vector3d(1.0, -0.5, 12.0);
  q.left.uv = cam.ProjectLeft(q.p_cam);
  q.right.uv = cam.ProjectRight(q.p_cam);
  const StereoFeature before = q;
  const Eigen::Matrix2d S = Eigen::Vector2d(4.0, 0.25).asDiagonal();
  AddCommonShiftCovariance(S, cam, &q);
  EXPECT_EQ(q.left.covariance, before.left.covariance + S);
  EXPECT_EQ(q.right.covariance, before.right.covariance + S);
  const double sx = 12.0 / cam.fx, sy = 12.0 / cam.fy;
  EXPECT_NEAR(q.covariance(0, 0) - before.covariance(0, 0), 4.0 * sx * sx, 1e-15);
  EXPECT_NEAR(q.covariance(1, 1) - before.covariance(1, 1), 0.25 * sy * sy, 1e-15);
  EXPECT_EQ(q.covariance(2, 2), before.covariance(2, 2));  // the disparity is kept
  // A point without a positive depth, or a non-finite S, is left alone.
  StereoFeature behind = before;
  behind.p_cam.z() = -1.0;
  AddCommonShiftCovariance(S, cam, &behind);
  EXPECT_EQ(behind.left.covariance, before.left.covariance);
  StereoFeature nan = before;
  AddCommonShiftCovariance(S * std::nan(""), cam, &nan);
  EXPECT_EQ(nan.covariance, before.covariance);
}

}  // namespace
}  // namespace internal
}  // namespace vo
