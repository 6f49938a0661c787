// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Conformance suites for the six stage interfaces, for vo's own stages and for
// plugin authors. Each suite is a value-parameterised GoogleTest over stage
// names; it creates the stage through the registry with default options and
// checks the interface contract on a synthetic, exactly known scene.
//
//   #include "vo/testing/conformance.h"
//   INSTANTIATE_TEST_SUITE_P(MyPlugin, DetectorConformance, ::testing::Values("my_detector"));
//
// Header-only; needs GoogleTest. Include it in exactly one .cpp of a test binary
// (it defines the TEST_P bodies).
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "vo/detector.h"
#include "vo/motion_solver.h"
#include "vo/outlier_rejector.h"
#include "vo/parallel.h"
#include "vo/refiner.h"
#include "vo/registry.h"
#include "vo/stereo_matcher.h"
#include "vo/testing/refiner_scene.h"
#include "vo/tracker.h"

namespace vo {
namespace testing {

/// A textured fronto-parallel plane at `depth` metres; the camera moves along
/// x by whole pixels per frame, so every image is an exact crop of one texture.
struct ConformanceScene {
  StereoCamera camera;
  double depth = 4.0;
  int shift_px = 6;  ///< image motion per frame
  cv::Mat texture;
  ConformanceScene() {
    camera.fx = camera.fy = 400;
    camera.cx = 199.5;
    camera.cy = 149.5;
    camera.baseline = 0.2;  // 20 px disparity at 4 m
    camera.width = 400;
    camera.height = 300;
    cv::RNG rng(11);
    cv::Mat t(360, 700, CV_32FC1);
    rng.fill(t, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(t, t, cv::Size(0, 0), 1.6);
    cv::normalize(t, t, 10, 245, cv::NORM_MINMAX);
    t.convertTo(texture, CV_8UC1);
  }
  int disparity() const { return static_cast<int>(std::lround(camera.fx * camera.baseline / depth)); }
  double step_m() const { return shift_px * depth / camera.fx; }
  FrameState Frame(int k, int levels) const {
    FrameState f;
    f.index = k;
    const int x0 = 20 + k * shift_px;
    BuildPyramid(texture(cv::Rect(x0, 30, camera.width, camera.height)), levels, &f.left_pyramid);
    BuildPyramid(texture(cv::Rect(x0 + disparity(), 30, camera.width, camera.height)), levels,
                 &f.right_pyramid);
    return f;
  }
};

inline std::string ParamName(const ::testing::TestParamInfo<std::string>& info) {
  return info.param;
}

// ----------------------------------------------------------------------------
class DetectorConformance : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Detector> Make() {
    auto d = Registry<Detector>::Create(GetParam(), ConfigNode());
    EXPECT_TRUE(d.ok()) << d.status().ToString();
    return d.ok() ? std::move(d).value() : nullptr;
  }
};

TEST_P(DetectorConformance, FindsSortedFeaturesInsideTheImage) {
  auto d = Make();
  ASSERT_TRUE(d);
  ConformanceScene scene;
  FrameState f = scene.Frame(0, d->RequiredPyramidLevels());
  FeatureSet out;
  ASSERT_TRUE(d->Detect(f.left_pyramid, ImageSide::kLeft, {}, &out).ok());
  ASSERT_GE(out.size(), 20u) << GetParam() << " found too few features on a textured image";
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Eigen::Vector2d& uv = out.features[i].uv;
    EXPECT_TRUE(uv.x() >= 0 && uv.y() >= 0 && uv.x() <= scene.camera.width - 1 &&
                uv.y() <= scene.camera.height - 1);
    if (i > 0) {
      EXPECT_LE(out.features[i].score, out.features[i - 1].score);
    }
  }
  if (d->ProducesDescriptors()) {
    EXPECT_EQ(out.descriptors.rows, static_cast<int>(out.size()));
  }
}

TEST_P(DetectorConformance, IsDeterministicAndSurvivesBadImages) {
  auto d1 = Make();
  auto d2 = Make();
  ASSERT_TRUE(d1 && d2);
  ConformanceScene scene;
  FrameState f = scene.Frame(0, d1->RequiredPyramidLevels());
  FeatureSet a, b;
  ASSERT_TRUE(d1->Detect(f.left_pyramid, ImageSide::kLeft, {}, &a).ok());
  ASSERT_TRUE(d2->Detect(f.left_pyramid, ImageSide::kLeft, {}, &b).ok());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a.features[i].uv, b.features[i].uv);
  FeatureSet out;
  EXPECT_FALSE(d1->Detect({cv::Mat()}, ImageSide::kLeft, {}, &out).ok());
  EXPECT_FALSE(d1->Detect({cv::Mat(50, 50, CV_32FC1, cv::Scalar(0))}, ImageSide::kLeft, {}, &out).ok());
  std::vector<cv::Mat> flat;
  BuildPyramid(cv::Mat(300, 400, CV_8UC1, cv::Scalar(128)), d1->RequiredPyramidLevels(), &flat);
  EXPECT_TRUE(d1->Detect(flat, ImageSide::kLeft, {}, &out).ok());
  EXPECT_LE(out.size(), 5u) << "features on a flat image";
  std::vector<cv::Mat> tiny;
  BuildPyramid(cv::Mat(1, 1, CV_8UC1, cv::Scalar(3)), 1, &tiny);
  EXPECT_TRUE(d1->Detect(tiny, ImageSide::kLeft, {}, &out).ok());
  EXPECT_EQ(out.size(), 0u);
}

namespace conformance_detail {
inline void ExpectSameFeatures(const FeatureSet& a, const FeatureSet& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.features[i].uv, b.features[i].uv) << what << " feature " << i;
    EXPECT_EQ(a.features[i].score, b.features[i].score) << what << " feature " << i;
  }
  ASSERT_EQ(a.descriptors.size(), b.descriptors.size()) << what;
  if (!a.descriptors.empty()) {
    EXPECT_EQ(cv::norm(a.descriptors, b.descriptors, cv::NORM_INF), 0.0) << what;
  }
  EXPECT_EQ(a.level, b.level) << what;
}
}  // namespace conformance_detail

// DetectStereo (serial or on a 3-thread runner) gives what Detect on the left,
// then on the right gives, frame after frame (adaptive state included).
TEST_P(DetectorConformance, DetectStereoEqualsDetectLeftThenRightOnAnyRunner) {
  auto plain = Make();
  auto serial = Make();
  auto threaded = Make();
  ASSERT_TRUE(plain && serial && threaded);
  const std::unique_ptr<TaskRunner> runner = MakeTaskRunner(3);
  threaded->SetTaskRunner(runner.get());
  ConformanceScene scene;
  for (int k = 0; k < 3; ++k) {
    FrameState f = scene.Frame(k, plain->RequiredPyramidLevels());
    FeatureSet left, right;
    ASSERT_TRUE(plain->Detect(f.left_pyramid, ImageSide::kLeft, {}, &left).ok());
    ASSERT_TRUE(plain->Detect(f.right_pyramid, ImageSide::kRight, {}, &right).ok());
    for (Detector* d : {serial.get(), threaded.get()}) {
      FeatureSet l2, r2;
      ASSERT_TRUE(d->DetectStereo(f.left_pyramid, f.right_pyramid, {}, &l2, &r2).ok());
      conformance_detail::ExpectSameFeatures(left, l2, "left");
      conformance_detail::ExpectSameFeatures(right, r2, "right");
    }
  }
  FeatureSet a, b;
  EXPECT_FALSE(plain->DetectStereo({cv::Mat()}, {cv::Mat()}, {}, &a, &b).ok());
  EXPECT_FALSE(plain->DetectStereo({}, {}, {}, nullptr, &b).ok());
}

// ----------------------------------------------------------------------------
class StereoMatcherConformance : public ::testing::TestWithParam<std::string> {};

TEST_P(StereoMatcherConformance, TriangulatesAKnownPlane) {
  auto m = Registry<StereoMatcher>::Create(GetParam(), ConfigNode());
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ConformanceScene scene;
  FrameState f = scene.Frame(0, std::max(1, (*m)->RequiredPyramidLevels()));
  FeatureSet left;
  for (int y = 40; y < 260; y += 20) {
    for (int x = 60; x < 340; x += 20) {
      Feature2D ft;
      ft.uv = Eigen::Vector2d(x, y);
      ft.track_id = y * 1000 + x;
      left.features.push_back(ft);
    }
  }
  if ((*m)->NeedsDescriptors() || (*m)->NeedsRightFeatures()) {
    GTEST_SKIP() << GetParam() << " needs detector output (descriptors / right features); "
                 << "covered by its own tests";
  }
  std::vector<StereoFeature> out;
  ASSERT_TRUE((*m)->Match(f, scene.camera, left, &out).ok());
  EXPECT_GE(out.size(), left.size() * 8 / 10) << "acceptance on an ideal textured plane";
  for (const StereoFeature& s : out) {
    ASSERT_GE(s.left_index, 0);
    ASSERT_LT(s.left_index, static_cast<int>(left.size()));
    EXPECT_NEAR(s.p_cam.z(), scene.depth, 0.1);
    EXPECT_NEAR(s.left.uv.x() - s.right.uv.x(), scene.disparity(), 0.3);
    EXPECT_TRUE(s.covariance.allFinite());
    EXPECT_GT(s.covariance.determinant(), 0.0);
    EXPECT_LT((s.covariance - s.covariance.transpose()).norm(), 1e-9 * s.covariance.norm() + 1e-15);
  }
}

// ----------------------------------------------------------------------------
class MotionSolverConformance : public ::testing::TestWithParam<std::string> {
 protected:
  static void MakeProblem(const Eigen::Isometry3d& T_prev_curr, int n, std::vector<StereoFeature>* P,
                          std::vector<StereoFeature>* Q, const StereoCamera& cam) {
    cv::RNG rng(3);
    for (int i = 0; i < n; ++i) {
      StereoFeature q;
      q.p_cam = Eigen::Vector3d(rng.uniform(-4.0, 4.0), rng.uniform(-2.0, 2.0), rng.uniform(4.0, 20.0));
      q.covariance = Eigen::Matrix3d::Identity() * 1e-4;
      q.left.uv = cam.ProjectLeft(q.p_cam);
      q.right.uv = cam.ProjectRight(q.p_cam);
      StereoFeature p = q;
      p.p_cam = T_prev_curr * q.p_cam;
      p.left.uv = cam.ProjectLeft(p.p_cam);
      p.right.uv = cam.ProjectRight(p.p_cam);
      P->push_back(p);
      Q->push_back(q);
    }
  }
};

TEST_P(MotionSolverConformance, RecoversAnExactMotionAndFailsOnTooFewPoints) {
  auto s = Registry<MotionSolver>::Create(GetParam(), ConfigNode());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ConformanceScene scene;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.1, -0.05, 0.8);
  std::vector<StereoFeature> P, Q;
  MakeProblem(T, 40, &P, &Q, scene.camera);
  std::vector<std::uint8_t> inlier(P.size(), 1);
  MotionProblem pb;
  pb.prev = &P;
  pb.curr = &Q;
  pb.inlier = &inlier;
  pb.camera = &scene.camera;
  MotionEstimate e;
  ASSERT_TRUE((*s)->Solve(pb, &e).ok());
  ASSERT_TRUE(e.success) << e.failure_reason;
  EXPECT_LT((e.T_prev_curr.matrix() - T.matrix()).norm(), 1e-6);
  if (e.covariance_valid) {
    EXPECT_TRUE(e.covariance.allFinite());
    EXPECT_LT((e.covariance - e.covariance.transpose()).norm(), 1e-9 * (1 + e.covariance.norm()));
  }
  std::vector<std::uint8_t> two(P.size(), 0);
  two[0] = two[1] = 1;
  pb.inlier = &two;
  MotionEstimate f;
  ASSERT_TRUE((*s)->Solve(pb, &f).ok());
  EXPECT_FALSE(f.success);
  EXPECT_FALSE(f.failure_reason.empty());
  EXPECT_FALSE(f.covariance_valid);
}

// ----------------------------------------------------------------------------
class OutlierRejectorConformance : public ::testing::TestWithParam<std::string> {};

TEST_P(OutlierRejectorConformance, OnlyClearsEntriesKeepsExactInliersAndIsDeterministic) {
  auto r = Registry<OutlierRejector>::Create(GetParam(), ConfigNode());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ConformanceScene scene;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.05, 0, 0.5);
  std::vector<StereoFeature> P, Q;
  cv::RNG rng(5);
  for (int i = 0; i < 60; ++i) {
    StereoFeature q;
    q.p_cam = Eigen::Vector3d(rng.uniform(-3.0, 3.0), rng.uniform(-1.0, 1.0), rng.uniform(5.0, 15.0));
    q.covariance = Eigen::Matrix3d::Identity() * 1e-4;
    q.left.uv = scene.camera.ProjectLeft(q.p_cam);
    q.right.uv = scene.camera.ProjectRight(q.p_cam);
    StereoFeature p = q;
    p.p_cam = T * q.p_cam;
    p.left.uv = scene.camera.ProjectLeft(p.p_cam);
    p.right.uv = scene.camera.ProjectRight(p.p_cam);
    P.push_back(p);
    Q.push_back(q);
  }
  MotionEstimate motion;
  motion.success = true;
  motion.T_prev_curr = T;
  motion.covariance = Matrix6d::Identity() * 1e-8;
  motion.covariance_valid = true;
  RejectionInput in;
  in.prev = &P;
  in.curr = &Q;
  in.camera = &scene.camera;
  in.motion = &motion;
  std::vector<std::uint8_t> a(P.size(), 1);
  a[3] = 0;  // already rejected: must stay rejected
  std::vector<std::uint8_t> b = a;
  ASSERT_TRUE((*r)->Reject(in, &a).ok());
  auto r2 = Registry<OutlierRejector>::Create(GetParam(), ConfigNode());
  ASSERT_TRUE(r2.ok());
  ASSERT_TRUE((*r2)->Reject(in, &b).ok());
  EXPECT_EQ(a, b) << "not deterministic";
  EXPECT_EQ(a[3], 0);
  EXPECT_GE(std::count(a.begin(), a.end(), 1), 53) << "rejected exact inliers";
  std::vector<std::uint8_t> wrong(P.size() + 1, 1);
  EXPECT_FALSE((*r)->Reject(in, &wrong).ok());
}

// ----------------------------------------------------------------------------
class TrackerConformance : public ::testing::TestWithParam<std::string> {};

TEST_P(TrackerConformance, ProducesValidMatchesOnAnEasyPair) {
  auto t = Registry<Tracker>::Create(GetParam(), ConfigNode());
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  if ((*t)->NeedsDescriptors()) {
    GTEST_SKIP() << GetParam() << " needs descriptors; covered by its own tests and the pipeline tests";
  }
  ConformanceScene scene;
  const int levels = std::max(1, (*t)->RequiredPyramidLevels());
  FrameState prev = scene.Frame(0, levels), curr = scene.Frame(1, levels);
  for (int y = 50; y < 250; y += 25) {
    for (int x = 70; x < 330; x += 25) {
      StereoFeature s;
      s.left.uv = Eigen::Vector2d(x, y);
      s.right.uv = Eigen::Vector2d(x - scene.disparity(), y);
      ASSERT_TRUE(scene.camera.Triangulate(s.left.uv, s.right.uv, &s.p_cam));
      s.covariance = Eigen::Matrix3d::Identity() * 1e-3;
      prev.stereo.push_back(s);
    }
  }
  TrackingInput in;
  in.prev = &prev;
  in.curr = &curr;
  in.camera = &scene.camera;
  in.T_prev_curr_predicted.translation() = Eigen::Vector3d(scene.step_m(), 0, 0);
  in.prediction_covariance = Matrix6d::Identity() * 1e-4;
  in.prediction_source = vo::PredictionSource::kConstantVelocity;
  TrackingOutput out;
  ASSERT_TRUE((*t)->Track(in, &out).ok());
  if ((*t)->mode() == TrackerMode::kTrackIntoLeft) {
    ASSERT_EQ(out.curr_left.size(), out.matches.size());
    EXPECT_GE(out.matches.size(), prev.stereo.size() * 8 / 10);
    for (std::size_t i = 0; i < out.matches.size(); ++i) {
      const Eigen::Vector2d expected =
          prev.stereo[static_cast<std::size_t>(out.matches[i].prev)].left.uv -
          Eigen::Vector2d(scene.shift_px, 0);
      EXPECT_LT((out.curr_left[i].uv - expected).norm(), 0.3);
    }
  }
}

// ----------------------------------------------------------------------------
class RefinerConformance : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Refiner> Make() {
    auto r = Registry<Refiner>::Create(GetParam(), ConfigNode());
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? std::move(r).value() : nullptr;
  }
  static int Frames(const Refiner& r) { return std::max(2, std::min(r.window_frames(), 6)); }
};

TEST_P(RefinerConformance, KeepsAnExactWindowAndItsOldestPose) {
  auto r = Make();
  ASSERT_TRUE(r);
  EXPECT_GE(r->window_frames(), 0);
  RefinerScene scene;
  std::vector<Eigen::Isometry3d> truth;
  const std::vector<WindowFrame> window = scene.Window(Frames(*r), 80, 0.0, 1, &truth);
  RefinerInput in;
  in.frames = &window;
  in.camera = &scene.camera;
  RefinerOutput out;
  ASSERT_TRUE(r->Refine(in, &out).ok());
  ASSERT_EQ(out.T_world_cam.size(), window.size());
  EXPECT_TRUE(out.T_world_cam.front().matrix() == window.front().T_world_cam.matrix())
      << "the oldest pose is the gauge";
  for (std::size_t k = 0; k < window.size(); ++k) {
    EXPECT_LT((out.T_world_cam[k].matrix() - truth[k].matrix()).norm(), 1e-6) << "frame " << k;
  }
  if (!out.refined) {
    EXPECT_FALSE(out.failure_reason.empty());
  }
  if (out.covariance_valid) {
    EXPECT_TRUE(out.covariance.allFinite());
    EXPECT_LT((out.covariance - out.covariance.transpose()).norm(), 1e-9 * (1 + out.covariance.norm()));
    EXPECT_GT(out.covariance.determinant(), 0.0);
  }
}

TEST_P(RefinerConformance, RefusesBadInputAndIsDeterministic) {
  auto r1 = Make();
  auto r2 = Make();
  ASSERT_TRUE(r1 && r2);
  RefinerScene scene;
  std::vector<Eigen::Isometry3d> truth;
  std::vector<WindowFrame> window = scene.Window(Frames(*r1), 60, 0.5, 2, &truth);
  RefinerInput in;
  in.frames = &window;
  in.camera = &scene.camera;
  RefinerOutput a, b;
  ASSERT_TRUE(r1->Refine(in, &a).ok());
  ASSERT_TRUE(r2->Refine(in, &b).ok());
  ASSERT_EQ(a.T_world_cam.size(), b.T_world_cam.size());
  for (std::size_t k = 0; k < a.T_world_cam.size(); ++k) {
    EXPECT_TRUE(a.T_world_cam[k].matrix() == b.T_world_cam[k].matrix()) << "not deterministic";
  }
  RefinerOutput out;
  EXPECT_FALSE(r1->Refine(RefinerInput(), &out).ok());
  EXPECT_FALSE(r1->Refine(in, nullptr).ok());
  const std::vector<WindowFrame> empty;
  RefinerInput none = in;
  none.frames = &empty;
  EXPECT_FALSE(r1->Refine(none, &out).ok());
  std::vector<WindowFrame> twice = window;
  twice.back().observations.push_back(twice.back().observations.front());
  in.frames = &twice;
  EXPECT_FALSE(r1->Refine(in, &out).ok()) << "two observations of one landmark in a frame";
  std::vector<WindowFrame> nan = window;
  nan.back().T_world_cam.translation().x() = std::nan("");
  in.frames = &nan;
  EXPECT_FALSE(r1->Refine(in, &out).ok()) << "non-finite pose";
}

}  // namespace testing
}  // namespace vo

