// vo-test-libs: vo_core vo_stereo_matcher_brief_stereo vo_stereo_matcher_box_candidates vo_geometry_triangulation vo_detector_fast_grid vo_detector_fast9 vo_detector_blur_measure vo_detector_brief vo_detector_gaussian_u8 vo_correlation
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/stereo_matcher/brief_stereo.h"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/data_dir.h"
#include "support/texture.h"
#include "vo/descriptor/brief.h"
#include "vo/detector/fast_grid.h"
#include "vo/parallel.h"

namespace vo {
namespace {

cv::Mat WideScene(int w, int h, unsigned seed) {
  cv::Mat img = testing::RandomShapes(w, h, seed);
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.7);
  return img;
}

StereoCamera SynthCamera() {
  StereoCamera c;
  c.fx = c.fy = 500;
  c.cx = 320;
  c.cy = 240;
  c.baseline = 0.5;
  c.width = 640;
  c.height = 480;
  return c;
}

// Two fronto-parallel planes: rows < 240 at disparity 20 px (Z = 12.5 m),
// rows >= 240 at 40 px (Z = 6.25 m). right(u, v) = left(u + d(v), v).
void PlanesPair(cv::Mat* left, cv::Mat* right, int dy = 0) {
  const cv::Mat wide = WideScene(640 + 120, 480 + 40, 11);
  *left = wide(cv::Rect(60, 20, 640, 480)).clone();
  right->create(480, 640, CV_8UC1);
  for (int v = 0; v < 480; ++v) {
    const int d = v < 240 ? 20 : 40;
    wide(cv::Rect(60 + d, 20 + v + dy, 640, 1)).copyTo((*right)(cv::Rect(0, v, 640, 1)));
  }
}

struct StereoInput {
  FrameState frame;
  FeatureSet left;
};

void Detect(const cv::Mat& l, const cv::Mat& r, StereoInput* s, int warmup = 4) {
  FastGridOptions o;
  auto det = MakeFastGridDetector(o);
  ASSERT_TRUE(det.ok());
  s->frame.left_pyramid = {l};
  s->frame.right_pyramid = {r};
  for (int i = 0; i < warmup; ++i) {  // let the thresholds settle as in a sequence
    ASSERT_TRUE((*det)->Detect({l}, ImageSide::kLeft, {}, &s->left).ok());
    ASSERT_TRUE((*det)->Detect({r}, ImageSide::kRight, {}, &s->frame.right_features).ok());
  }
  s->frame.left_features = s->left;
}

std::unique_ptr<BriefStereoMatcher> Make(const BriefStereoOptions& o = {}) {
  auto m = MakeBriefStereoMatcher(o);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return std::move(m).value();
}

TEST(BriefStereo, RecoversDepthOfTwoPlanes) {
  cv::Mat l, r;
  PlanesPair(&l, &r);
  StereoInput s;
  Detect(l, r, &s);
  const StereoCamera cam = SynthCamera();
  auto m = Make();
  EXPECT_EQ(m->name(), "brief_stereo");
  EXPECT_TRUE(m->NeedsRightFeatures());
  EXPECT_TRUE(m->NeedsDescriptors());
  std::vector<StereoFeature> out;
  ASSERT_TRUE(m->Match(s.frame, cam, s.left, &out).ok());
  const BriefStereoMatcher* diag = m.get();
  ASSERT_NE(diag, nullptr);
  ASSERT_EQ(diag->last_geometric_errors().size(), out.size());
  int good = 0, counted = 0;
  for (const StereoFeature& f : out) {
    ASSERT_GE(f.left_index, 0);
    ASSERT_LT(f.left_index, static_cast<int>(s.left.size()));
    ASSERT_GE(f.right_index, 0);
    EXPECT_EQ(f.left.uv, s.left.features[f.left_index].uv);
    EXPECT_EQ(f.right.uv, s.frame.right_features.features[f.right_index].uv);
    EXPECT_GT(f.p_cam.z(), 0.0);
    EXPECT_GT(f.covariance.determinant(), 0.0);
    EXPECT_NEAR(f.left.covariance(0, 0), 0.25, 1e-12);
    // p_cam reprojects onto the measurement up to the optimal correction
    // (FAST positions are integers, so |dy| of 1-2 px can occur).
    EXPECT_LE((cam.ProjectLeft(f.p_cam) - f.left.uv).norm(), 1.0 + 1e-9);
    const double v = f.left.uv.y();
    if (std::abs(v - 240) < 30) continue;  // patches straddle the depth edge
    ++counted;
    const double z_true = v < 240 ? 12.5 : 6.25;
    good += std::abs(f.p_cam.z() - z_true) < 0.02 * z_true;
  }
  std::printf("planes: %zu left, %zu right, %zu matches, %d/%d depth within 2%%, mean eq4.2 %.4f m\n",
              s.left.size(), s.frame.right_features.size(), out.size(), good, counted,
              diag->last_stats().mean_geometric_error);
  ASSERT_GT(counted, 300);
  EXPECT_GT(good, 0.97 * counted);
}

// threads: the left features are matched in chunks on the runner; every
// output (features, geometric errors, counts, means) equals the serial one.
TEST(BriefStereo, ChunkedOnAThreeThreadRunnerEqualsSerial) {
  cv::Mat l, r;
  PlanesPair(&l, &r);
  StereoInput s;
  Detect(l, r, &s);
  ASSERT_GT(s.left.size(), 3u * 64u) << "too few features to split into chunks";
  const StereoCamera cam = SynthCamera();
  for (const char* subpixel : {"none", "patch"}) {
    BriefStereoOptions o;
    o.subpixel = subpixel;
    auto serial = Make(o);
    auto threaded = Make(o);
    const std::unique_ptr<TaskRunner> runner = MakeTaskRunner(3);
    threaded->SetTaskRunner(runner.get());
    std::vector<StereoFeature> a, b;
    ASSERT_TRUE(serial->Match(s.frame, cam, s.left, &a).ok());
    ASSERT_TRUE(threaded->Match(s.frame, cam, s.left, &b).ok());
    ASSERT_GT(a.size(), 100u);
    ASSERT_EQ(a.size(), b.size()) << subpixel;
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].left_index, b[k].left_index);
      EXPECT_EQ(a[k].right_index, b[k].right_index);
      EXPECT_EQ(a[k].right.uv, b[k].right.uv);
      EXPECT_EQ(a[k].p_cam, b[k].p_cam);
      EXPECT_EQ(a[k].covariance, b[k].covariance);
    }
    EXPECT_EQ(serial->last_geometric_errors(), threaded->last_geometric_errors());
    const BriefStereoStats &x = serial->last_stats(), &y = threaded->last_stats();
    EXPECT_EQ(x.no_candidate, y.no_candidate);
    EXPECT_EQ(x.rejected_distance, y.rejected_distance);
    EXPECT_EQ(x.rejected_ratio, y.rejected_ratio);
    EXPECT_EQ(x.rejected_left_right, y.rejected_left_right);
    EXPECT_EQ(x.rejected_epipolar, y.rejected_epipolar);
    EXPECT_EQ(x.rejected_triangulation, y.rejected_triangulation);
    EXPECT_EQ(x.rejected_subpixel, y.rejected_subpixel);
    EXPECT_EQ(x.accepted, y.accepted);
    EXPECT_EQ(x.mean_abs_dy, y.mean_abs_dy);
    EXPECT_EQ(x.mean_geometric_error, y.mean_geometric_error);
  }
}

// subpixel: a fronto-parallel plane at a fractional disparity (right =
// left shifted by 20.3 px, bilinear on a smooth texture). FAST corners sit on
// the pixel grid, so the descriptor disparity is off by ~0.3 px; the patch
// refinement recovers it to a few hundredths.
TEST(BriefStereo, SubpixelRecoversAFractionalDisparity) {
  cv::Mat wide = WideScene(760, 520, 5);
  cv::GaussianBlur(wide, wide, cv::Size(0, 0), 1.2);
  const double d_true = 20.3;
  cv::Mat l = wide(cv::Rect(60, 20, 640, 480)).clone(), r;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 60 + d_true, 0, 1, 20);
  cv::warpAffine(wide, r, shift, cv::Size(640, 480), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
  StereoInput s;
  Detect(l, r, &s);
  const StereoCamera cam = SynthCamera();
  auto median_error = [&](const char* subpixel_mode, int* n, int* rejected) {
    const bool subpixel = std::string(subpixel_mode) != "none";
    BriefStereoOptions o;
    o.subpixel = subpixel_mode;
    auto m = Make(o);
    std::vector<StereoFeature> out;
    EXPECT_TRUE(m->Match(s.frame, cam, s.left, &out).ok());
    std::vector<double> e;
    for (const StereoFeature& f : out) {
      e.push_back(std::abs(f.left.uv.x() - f.right.uv.x() - d_true));
      if (subpixel) {
        EXPECT_EQ(f.right.uv.y(), f.left.uv.y());
      }
    }
    *n = static_cast<int>(out.size());
    *rejected = m->last_stats().rejected_subpixel;
    if (e.empty()) return 1e9;
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    return e[e.size() / 2];
  };
  int n0 = 0, n1 = 0, n2 = 0, rej0 = 0, rej1 = 0, rej2 = 0;
  const double e0 = median_error("none", &n0, &rej0);
  const double e1 = median_error("patch", &n1, &rej1);
  const double e2 = median_error("lk", &n2, &rej2);
  std::printf("fractional disparity: median |error| %.3f px on the grid (%d matches), %.3f px "
              "refined (%d matches, %d rejected)\n", e0, n0, e1, n1, rej1);
  ASSERT_GT(n0, 200);
  EXPECT_EQ(rej0, 0);
  EXPECT_GT(e0, 0.2);
  EXPECT_LT(e1, 0.05);
  EXPECT_GT(n1, 0.9 * n0);
  // subpixel lk: Lucas-Kanade from the matched corner, the row kept.
  std::printf("lk: median |error| %.3f px (%d matches, %d rejected)\n", e2, n2, rej2);
  EXPECT_LT(e2, 0.05);
  EXPECT_GT(n2, 0.9 * n0);
}

TEST(BriefStereo, RejectsMatchesOutsideTheDepthBox) {
  cv::Mat l, r;
  PlanesPair(&l, &r);
  StereoInput s;
  Detect(l, r, &s);
  const StereoCamera cam = SynthCamera();
  BriefStereoOptions o;
  o.min_depth = 8.0;  // d_max = 250 / 8 = 31.25 px: the near plane (40 px) is out
  auto m = Make(o);
  std::vector<StereoFeature> out;
  ASSERT_TRUE(m->Match(s.frame, cam, s.left, &out).ok());
  int near_plane = 0, far_plane = 0, near_left = 0;
  for (const Feature2D& f : s.left.features) near_left += f.uv.y() > 270;
  for (const StereoFeature& f : out) {
    EXPECT_LE(f.left.uv.x() - f.right.uv.x(), 250.0 / 8.0 + 1e-9);
    EXPECT_GE(f.p_cam.z(), 8.0 - 0.1);
    if (f.left.uv.y() > 270) ++near_plane;
    if (f.left.uv.y() < 210) ++far_plane;
  }
  std::printf("depth box: %d far-plane matches, %d near-plane (of %d) wrongly matched\n", far_plane,
              near_plane, near_left);
  EXPECT_GT(far_plane, 300);
  EXPECT_LT(near_plane, 0.05 * near_left);
}

TEST(BriefStereo, VerticalOffsetFailsTheEpipolarCheckAndBox) {
  cv::Mat l, r;
  const StereoCamera cam = SynthCamera();
  {
    PlanesPair(&l, &r, 5);  // right image 5 px too low: inside the 15 px box
    StereoInput s;
    Detect(l, r, &s);
    auto m = Make();
    std::vector<StereoFeature> out;
    ASSERT_TRUE(m->Match(s.frame, cam, s.left, &out).ok());
    const auto& st = m->last_stats();
    EXPECT_GT(st.rejected_epipolar, 300) << "descriptors match but violate x_r^T F x_l = 0";
    EXPECT_LT(out.size(), 20u);
    BriefStereoOptions loose;
    loose.epipolar_threshold = 6.0;
    auto m2 = Make(loose);
    ASSERT_TRUE(m2->Match(s.frame, cam, s.left, &out).ok());
    EXPECT_GT(out.size(), 300u);
    for (const StereoFeature& f : out) {
      // Measured rows are kept (5 px +- FAST's integer jitter) while p_cam
      // comes from the corrected, same-row points.
      EXPECT_NEAR(f.left.uv.y() - f.right.uv.y(), 5.0, 1.0 + 1e-9);
      EXPECT_NEAR(cam.ProjectLeft(f.p_cam).y(), cam.ProjectRight(f.p_cam).y(), 1e-6);
    }
  }
  {
    PlanesPair(&l, &r, 20);  // outside the |dy| <= 15 box
    StereoInput s;
    Detect(l, r, &s);
    BriefStereoOptions loose;
    loose.epipolar_threshold = 100.0;
    auto m = Make(loose);
    std::vector<StereoFeature> out;
    ASSERT_TRUE(m->Match(s.frame, cam, s.left, &out).ok());
    // The true partner is 20 rows away: only (rare) wrong in-box matches remain.
    for (const StereoFeature& f : out) EXPECT_LE(std::abs(f.left.uv.y() - f.right.uv.y()), 15.0);
    EXPECT_LT(out.size(), 0.15 * s.left.size());
    auto strict = Make();
    ASSERT_TRUE(strict->Match(s.frame, cam, s.left, &out).ok());
    EXPECT_LT(out.size(), 0.02 * s.left.size()) << "epipolar check removes almost all of them";
  }
}

// Equal descriptor distances: the candidate first in row order wins, whatever
// the column order the box search visits them in (session 12's row bands are
// sorted by column).
TEST(BriefStereo, TiesGoToTheFirstCandidateInRowOrder) {
  const StereoCamera cam = SynthCamera();
  for (const bool swap : {false, true}) {
    FrameState frame;
    frame.left_pyramid = {cv::Mat(480, 640, CV_8UC1, cv::Scalar(0))};
    frame.right_pyramid = {cv::Mat(480, 640, CV_8UC1, cv::Scalar(0))};
    FeatureSet left;
    left.features.resize(1);
    left.features[0].uv = Eigen::Vector2d(300, 200);
    left.descriptors = cv::Mat(1, kBriefBytes, CV_8U, cv::Scalar(0xAA));
    // Right: two exact copies of the descriptor and one a bit off, in one
    // 4-px band; rows 200.6 / 199.6 / 200.2, columns left or right of each other.
    FeatureSet& right = frame.right_features;
    right.features.resize(3);
    right.features[0].uv = Eigen::Vector2d(swap ? 290 : 280, 200.6);
    right.features[1].uv = Eigen::Vector2d(swap ? 280 : 290, 199.6);
    right.features[2].uv = Eigen::Vector2d(285, 200.2);
    right.descriptors = cv::Mat(3, kBriefBytes, CV_8U, cv::Scalar(0xAA));
    right.descriptors.at<std::uint8_t>(2, 5) = 0xAB;
    frame.left_features = left;
    BriefStereoOptions o;
    o.ratio = 1.0;  // a tie would fail the ratio test
    auto m = Make(o);
    std::vector<StereoFeature> out;
    ASSERT_TRUE(m->Match(frame, cam, left, &out).ok());
    ASSERT_EQ(out.size(), 1u) << swap;
    EXPECT_EQ(out[0].right_index, 1) << swap;  // row 199.6: first in row order
  }
}

TEST(BriefStereo, InputErrors) {
  cv::Mat l, r;
  PlanesPair(&l, &r);
  StereoInput s;
  Detect(l, r, &s, 1);
  const StereoCamera cam = SynthCamera();
  auto m = Make();
  std::vector<StereoFeature> out;
  FeatureSet no_desc = s.left;
  no_desc.descriptors.release();
  EXPECT_FALSE(m->Match(s.frame, cam, no_desc, &out).ok());
  StereoInput bad = s;
  bad.frame.right_features.descriptors = cv::Mat(3, 32, CV_8U);
  EXPECT_FALSE(m->Match(bad.frame, cam, s.left, &out).ok());
  StereoInput empty_right = s;
  empty_right.frame.right_features.clear();
  EXPECT_TRUE(m->Match(empty_right.frame, cam, s.left, &out).ok());
  EXPECT_TRUE(out.empty());
  BriefStereoOptions o;
  o.max_depth = 0.5;
  EXPECT_FALSE(MakeBriefStereoMatcher(o).ok());
  o = BriefStereoOptions();
  o.covariance = "none";
  EXPECT_FALSE(MakeBriefStereoMatcher(o).ok());
}

std::string DataDir() { return testing::SharedDataDir(); }

bool ReadKittiCamera(const std::string& calib, int w, int h, StereoCamera* cam) {
  std::ifstream in(calib);
  std::string line;
  double P0[12] = {0}, P1[12] = {0};
  bool h0 = false, h1 = false;
  while (std::getline(in, line)) {
    std::istringstream is(line);
    std::string key;
    is >> key;
    double* P = key == "P0:" ? P0 : key == "P1:" ? P1 : nullptr;
    if (!P) continue;
    for (int i = 0; i < 12; ++i) is >> P[i];
    (key == "P0:" ? h0 : h1) = static_cast<bool>(is);
  }
  cam->fx = P0[0];
  cam->cx = P0[2];
  cam->fy = P0[5];
  cam->cy = P0[6];
  cam->baseline = -P1[3] / P1[0];
  cam->width = w;
  cam->height = h;
  return h0 && h1;
}

TEST(BriefStereo, KittiVerifiedMatches) {
  const std::string dir = DataDir() + "/kitti-06-000-050";
  if (!std::filesystem::exists(dir + "/image_0/000000.png")) GTEST_SKIP() << "needs " << dir;
  const cv::Mat l = cv::imread(dir + "/image_0/000000.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat r = cv::imread(dir + "/image_1/000000.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(l.empty() || r.empty());
  StereoCamera cam;
  ASSERT_TRUE(ReadKittiCamera(dir + "/calib.txt", l.cols, l.rows, &cam));
  ASSERT_TRUE(cam.Validate().ok());
  StereoInput s;
  Detect(l, r, &s);
  auto m = Make();
  std::vector<StereoFeature> out;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(m->Match(s.frame, cam, s.left, &out).ok());
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const auto& st = m->last_stats();
  std::printf("KITTI 06/000000: %zu left, %zu right features -> %d verified matches "
              "(no cand %d, dist %d, ratio %d, lr %d, epi %d, tri %d), mean |dy| %.3f px, "
              "mean eq4.2 %.3f m, %.2f ms\n",
              s.left.size(), s.frame.right_features.size(), st.accepted, st.no_candidate,
              st.rejected_distance, st.rejected_ratio, st.rejected_left_right,
              st.rejected_epipolar, st.rejected_triangulation, st.mean_abs_dy,
              st.mean_geometric_error, ms);
  RecordProperty("kitti_matches", st.accepted);
  EXPECT_GT(st.accepted, 150);
  EXPECT_LT(st.mean_abs_dy, 0.5) << "KITTI is rectified";
}

}  // namespace
}  // namespace vo
