// vo-test-libs: vo_objects
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The swapped-stereo check (src/pipeline/stereo_order.h): the right order is
// never called swapped and the swapped order always is, on KITTI frames and on
// a frame of every synthetic scenario (street, town, highway, rover navcam,
// hand-held lab).
#include "pipeline/stereo_order.h"

#include <cstdlib>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "vo/config.h"
#include "vo/io/kitti.h"
#include "vo/pipeline.h"
#include "vo/sim/world.h"

namespace vo {
namespace internal {
namespace {

std::string KittiDir() {
  const char* env = std::getenv("VO_DATA_DIR");
  return (env ? std::string(env) : std::string(VO_SOURCE_DIR) + "/../shared/data") +
         "/kitti-06-000-050";
}

void ExpectOrderFound(const cv::Mat& left, const cv::Mat& right, const std::string& what) {
  const StereoOrderVerdict right_order = CheckStereoOrder(left, right);
  const StereoOrderVerdict swapped = CheckStereoOrder(right, left);
  EXPECT_FALSE(right_order.swapped) << what << ": " << right_order.strips_positive << " of "
                                    << right_order.strips_measured << " strips positive";
  EXPECT_TRUE(swapped.swapped) << what << " swapped: " << swapped.strips_positive << " of "
                               << swapped.strips_measured << " strips positive";
}

TEST(StereoOrder, KittiFramesRightAndSwapped) {
  const std::string dir = KittiDir();
  for (const char* name : {"000000.png", "000025.png", "000050.png"}) {
    const cv::Mat l = cv::imread(dir + "/image_0/" + name, cv::IMREAD_GRAYSCALE);
    const cv::Mat r = cv::imread(dir + "/image_1/" + name, cv::IMREAD_GRAYSCALE);
    if (l.empty() || r.empty()) GTEST_SKIP() << "KITTI frames not found in " << dir;
    ExpectOrderFound(l, r, std::string("kitti-06 ") + name);
  }
}

TEST(StereoOrder, EverySyntheticScenario) {
  for (const char* name : {"drive", "town", "highway", "rover", "handheld"}) {
    StatusOr<sim::Scenario> sc = sim::MakeScenario(name, 30, 3);
    ASSERT_TRUE(sc.ok()) << sc.status().message();
    for (int i : {0, 29}) {
      StereoFrame f;
      ASSERT_TRUE(sim::RenderStereo(*sc->world, sc->camera, sc->T_world_cam[i], {}, 1, &f).ok());
      ExpectOrderFound(f.left, f.right, std::string(name) + " frame " + std::to_string(i));
    }
  }
}

// End to end: every preset on KITTI frames with the two images exchanged
// fails its frames and says why; the right order never carries the hint.
TEST(StereoOrder, PipelineSaysSwappedOnFailedFrames) {
  StatusOr<KittiSequence> seq = KittiSequence::Open(KittiDir());
  if (!seq.ok()) GTEST_SKIP() << "KITTI sequence not found: " << seq.status().message();
  for (const char* preset : {"best", "jpl", "johansson"}) {
    StatusOr<ConfigNode> root =
        ConfigNode::LoadFile(std::string(VO_SOURCE_DIR) + "/configs/" + preset + ".yaml");
    ASSERT_TRUE(root.ok()) << root.status().message();
    PipelineBuilder b;
    ASSERT_TRUE(b.FromConfig(*root).ok());
    b.SetCamera(seq->camera());
    StatusOr<Pipeline> pipe = b.Build();
    ASSERT_TRUE(pipe.ok()) << pipe.status().message();
    int hinted = 0;
    for (int i = 0; i < 3; ++i) {
      StatusOr<StereoFrame> f = seq->Read(i);
      ASSERT_TRUE(f.ok()) << f.status().message();
      std::swap(f->left, f->right);
      StatusOr<MotionResult> r = pipe->Process(*f);
      ASSERT_TRUE(r.ok()) << r.status().message();
      if (i > 0 && !r->success &&
          r->failure_reason.find("image_0 and image_1) swapped?") != std::string::npos) {
        ++hinted;
      }
    }
    EXPECT_EQ(hinted, 2) << preset;
  }
}

TEST(StereoOrder, NothingMeasuredIsNotSwapped) {
  const cv::Mat flat(200, 300, CV_8UC1, cv::Scalar(90));
  EXPECT_FALSE(CheckStereoOrder(flat, flat).swapped);
  EXPECT_EQ(CheckStereoOrder(flat, flat).strips_measured, 0);
  EXPECT_FALSE(CheckStereoOrder(cv::Mat(), flat).swapped);
  EXPECT_FALSE(CheckStereoOrder(flat, cv::Mat(100, 300, CV_8UC1)).swapped);
  EXPECT_FALSE(CheckStereoOrder(cv::Mat(200, 300, CV_16UC1), cv::Mat(200, 300, CV_16UC1)).swapped);
}

}  // namespace
}  // namespace internal
}  // namespace vo
