// vo-test-libs: vo_core vo_tracker_brief_temporal vo_outlier_rejector_ransac_f vo_outlier_rejector_epipolar_inliers vo_stereo_matcher_brief_stereo vo_stereo_matcher_box_candidates vo_geometry_triangulation vo_detector_fast_grid vo_detector_fast9 vo_detector_blur_measure vo_detector_brief vo_detector_gaussian_u8 vo_correlation
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/tracker/brief_temporal.h"

#include <algorithm>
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
#include "vo/outlier_rejector/ransac_f.h"
#include "vo/parallel.h"
#include "vo/stereo_matcher/brief_stereo.h"

namespace vo {
namespace {

StereoCamera Cam() {
  StereoCamera c;
  c.fx = c.fy = 500;
  c.cx = 320;
  c.cy = 240;
  c.baseline = 0.5;
  c.width = 640;
  c.height = 480;
  return c;
}

// Synthetic frames without images' features: every 3-D point carries a random
// descriptor; the current observation flips `flips` random bits of it.
struct World {
  std::vector<Eigen::Vector3d> points;
  std::vector<cv::Mat> desc;  // 1 x 32 each
};

World MakeWorld(int n, unsigned seed) {
  World w;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-6, 6), uy(-4, 4), uz(6, 30);
  for (int i = 0; i < n; ++i) {
    w.points.emplace_back(ux(rng), uy(rng), uz(rng));
    cv::Mat d(1, kBriefBytes, CV_8U);
    for (int k = 0; k < kBriefBytes; ++k) d.at<std::uint8_t>(0, k) = static_cast<std::uint8_t>(rng());
    w.desc.push_back(d);
  }
  return w;
}

// Observes the world from a camera at T_ref_cam; `order` permutes the stereo
// vector so indices differ between frames.
void Observe(const World& w, const Eigen::Isometry3d& T_ref_cam, int flips, unsigned seed,
             FrameState* f, std::vector<int>* point_of) {
  const StereoCamera cam = Cam();
  std::mt19937 rng(seed);
  f->left_pyramid = {cv::Mat(480, 640, CV_8U, cv::Scalar(0))};
  f->right_pyramid = {cv::Mat(480, 640, CV_8U, cv::Scalar(0))};
  f->ClearFeatures();
  point_of->clear();
  std::vector<int> order(w.points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::shuffle(order.begin(), order.end(), rng);
  cv::Mat dl(0, kBriefBytes, CV_8U), dr(0, kBriefBytes, CV_8U);
  for (int i : order) {
    const Eigen::Vector3d p = T_ref_cam.inverse() * w.points[i];
    if (p.z() < 1.0) continue;
    const Eigen::Vector2d l = cam.ProjectLeft(p), r = cam.ProjectRight(p);
    if (l.x() < 0 || l.x() > 639 || r.x() < 0 || l.y() < 0 || l.y() > 479) continue;
    cv::Mat a = w.desc[i].clone(), b = w.desc[i].clone();
    for (int k = 0; k < flips; ++k) {
      a.at<std::uint8_t>(0, rng() % 32) ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      b.at<std::uint8_t>(0, rng() % 32) ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    }
    StereoFeature s;
    s.left.uv = l;
    s.right.uv = r;
    s.p_cam = p;
    s.left_index = static_cast<int>(f->left_features.size());
    s.right_index = static_cast<int>(f->right_features.size());
    f->left_features.features.push_back(s.left);
    f->right_features.features.push_back(s.right);
    dl.push_back(a);
    dr.push_back(b);
    f->stereo.push_back(s);
    point_of->push_back(i);
  }
  f->left_features.descriptors = dl;
  f->right_features.descriptors = dr;
}

std::unique_ptr<Tracker> Make(const BriefTemporalOptions& o = {}) {
  auto t = MakeBriefTemporalTracker(o);
  EXPECT_TRUE(t.ok()) << t.status().ToString();
  return std::move(t).value();
}

TEST(BriefTemporal, MatchesSmallMotionAndUsesPrediction) {
  const World w = MakeWorld(400, 1);
  FrameState prev, curr;
  std::vector<int> pp, pc;
  Eigen::Isometry3d T_prev_curr = Eigen::Isometry3d::Identity();
  T_prev_curr.translation() = Eigen::Vector3d(0.05, 0, 0.3);
  Observe(w, Eigen::Isometry3d::Identity(), 0, 2, &prev, &pp);
  Observe(w, T_prev_curr, 10, 3, &curr, &pc);
  const StereoCamera cam = Cam();
  auto tr = Make();
  EXPECT_EQ(tr->name(), "brief_temporal");
  EXPECT_EQ(tr->mode(), TrackerMode::kMatchStereoFeatures);
  EXPECT_TRUE(tr->NeedsDescriptors());
  TrackingInput in;
  in.prev = &prev;
  in.curr = &curr;
  in.camera = &cam;
  TrackingOutput out;
  ASSERT_TRUE(tr->Track(in, &out).ok());
  int correct = 0;
  for (const TemporalMatch& m : out.matches) correct += pp[m.prev] == pc[m.curr];
  std::printf("small motion: %zu matches, %d correct (of %zu prev)\n", out.matches.size(), correct,
              prev.stereo.size());
  EXPECT_GT(out.matches.size(), 0.8 * prev.stereo.size());
  EXPECT_EQ(correct, static_cast<int>(out.matches.size()));

  // A 2.5 m sideways motion moves features by fx 2.5 / Z = 1250 / Z px, > 50 px
  // for Z < 25 m: without a prediction those are out of the box; with the
  // true motion as prediction they are found.
  Eigen::Isometry3d T_big = Eigen::Isometry3d::Identity();
  T_big.translation() = Eigen::Vector3d(2.5, 0, 0);
  Observe(w, T_big, 10, 4, &curr, &pc);
  int common = 0;
  for (int a : pp) common += std::count(pc.begin(), pc.end(), a) > 0;
  BriefTemporalOptions o;
  o.use_prediction = false;
  auto blind = Make(o);
  ASSERT_TRUE(blind->Track(in, &out).ok());
  int blind_correct = 0;
  for (const TemporalMatch& m : out.matches) {
    blind_correct += pp[m.prev] == pc[m.curr];
    // Nothing outside the 50 px box (Johansson 3.7.1) is ever matched.
    EXPECT_LE((prev.stereo[m.prev].left.uv - curr.stereo[m.curr].left.uv).lpNorm<Eigen::Infinity>(), 50.0);
  }
  const std::size_t blind_n = out.matches.size();
  in.T_prev_curr_predicted = T_big;
  in.prediction_source = vo::PredictionSource::kPrior;
  ASSERT_TRUE(tr->Track(in, &out).ok());
  int pred_correct = 0;
  for (const TemporalMatch& m : out.matches) pred_correct += pp[m.prev] == pc[m.curr];
  std::printf("2.5 m sideways: %d points in both frames; blind %zu matches (%d correct), "
              "predicted %zu (%d correct)\n",
              common, blind_n, blind_correct, out.matches.size(), pred_correct);
  ASSERT_GT(common, 100);
  EXPECT_LT(blind_correct, 0.3 * common);  // only the far points (Z > 25 m) move < 50 px
  EXPECT_GT(pred_correct, 0.8 * common);
  EXPECT_EQ(pred_correct, static_cast<int>(out.matches.size()));
}

// threads: the previous features are searched in chunks on the runner; the
// matches (the mutual check across chunks included) equal the serial ones.
// Every 5th point shares its descriptor with the next, so several previous
// features compete for one current feature, across chunk borders too.
TEST(BriefTemporal, ChunkedOnAThreeThreadRunnerEqualsSerial) {
  World w = MakeWorld(900, 8);
  for (std::size_t i = 0; i + 1 < w.desc.size(); i += 5) w.desc[i + 1] = w.desc[i].clone();
  FrameState prev, curr;
  std::vector<int> pp, pc;
  Eigen::Isometry3d T_prev_curr = Eigen::Isometry3d::Identity();
  T_prev_curr.translation() = Eigen::Vector3d(0.05, 0, 0.3);
  Observe(w, Eigen::Isometry3d::Identity(), 3, 2, &prev, &pp);
  Observe(w, T_prev_curr, 6, 3, &curr, &pc);
  ASSERT_GT(prev.stereo.size(), 3u * 64u);
  const StereoCamera cam = Cam();
  TrackingInput in;
  in.prev = &prev;
  in.curr = &curr;
  in.camera = &cam;
  for (bool mutual : {true, false}) {
    BriefTemporalOptions o;
    o.mutual = mutual;
    auto serial = Make(o);
    auto threaded = Make(o);
    const std::unique_ptr<TaskRunner> runner = MakeTaskRunner(3);
    threaded->SetTaskRunner(runner.get());
    TrackingOutput a, b;
    ASSERT_TRUE(serial->Track(in, &a).ok());
    ASSERT_TRUE(threaded->Track(in, &b).ok());
    ASSERT_GT(a.matches.size(), 100u);
    ASSERT_EQ(a.matches.size(), b.matches.size()) << "mutual " << mutual;
    for (std::size_t k = 0; k < a.matches.size(); ++k) {
      EXPECT_EQ(a.matches[k].prev, b.matches[k].prev);
      EXPECT_EQ(a.matches[k].curr, b.matches[k].curr);
    }
  }
}

TEST(BriefTemporal, RightImagesMustAgree) {
  const World w = MakeWorld(300, 5);
  FrameState prev, curr;
  std::vector<int> pp, pc;
  Observe(w, Eigen::Isometry3d::Identity(), 0, 6, &prev, &pp);
  Observe(w, Eigen::Isometry3d::Identity(), 5, 7, &curr, &pc);
  // Corrupt the right descriptors of the current frame: with check_right the
  // four-image link fails, without it the left images alone still match.
  cv::Mat& dr = curr.right_features.descriptors;
  for (int r = 0; r < dr.rows; ++r) {
    for (int k = 0; k < kBriefBytes; ++k) dr.at<std::uint8_t>(r, k) ^= 0x5A;
  }
  const StereoCamera cam = Cam();
  TrackingInput in;
  in.prev = &prev;
  in.curr = &curr;
  in.camera = &cam;
  TrackingOutput out;
  auto tr = Make();
  ASSERT_TRUE(tr->Track(in, &out).ok());
  EXPECT_EQ(out.matches.size(), 0u);
  BriefTemporalOptions o;
  o.check_right = false;
  auto left_only = Make(o);
  ASSERT_TRUE(left_only->Track(in, &out).ok());
  EXPECT_GT(out.matches.size(), 0.8 * prev.stereo.size());
}

TEST(BriefTemporal, InputErrors) {
  const World w = MakeWorld(50, 8);
  FrameState prev, curr;
  std::vector<int> pp, pc;
  Observe(w, Eigen::Isometry3d::Identity(), 0, 9, &prev, &pp);
  Observe(w, Eigen::Isometry3d::Identity(), 0, 10, &curr, &pc);
  const StereoCamera cam = Cam();
  TrackingInput in;
  in.prev = &prev;
  in.curr = &curr;
  in.camera = &cam;
  TrackingOutput out;
  auto tr = Make();
  curr.stereo[3].left_index = 999;
  EXPECT_FALSE(tr->Track(in, &out).ok());
  curr.stereo[3].left_index = 0;
  curr.left_features.descriptors.release();
  EXPECT_FALSE(tr->Track(in, &out).ok());
  curr.stereo.clear();
  curr.left_features.clear();
  EXPECT_TRUE(tr->Track(in, &out).ok());
  EXPECT_TRUE(out.matches.empty());
  BriefTemporalOptions bad;
  bad.ratio = 0;
  EXPECT_FALSE(MakeBriefTemporalTracker(bad).ok());
}

// ---- KITTI 06 frames 0 -> 1: detector + stereo + tracker + RANSAC-F ----

std::string DataDir() { return testing::SharedDataDir(); }

bool ReadRows(const std::string& file, int row, double out[12], const char* key) {
  std::ifstream in(file);
  std::string line;
  int k = 0;
  while (std::getline(in, line)) {
    std::istringstream is(line);
    if (key) {
      std::string name;
      is >> name;
      if (name != key) continue;
    } else if (k++ != row) {
      continue;
    }
    for (int i = 0; i < 12; ++i) is >> out[i];
    return static_cast<bool>(is);
  }
  return false;
}

TEST(BriefTemporal, KittiFrames0To1WithRansacF) {
  const std::string dir = DataDir() + "/kitti-06-000-050";
  if (!std::filesystem::exists(dir + "/image_0/000001.png")) GTEST_SKIP() << "needs " << dir;
  double P0[12], P1[12], G0[12], G1[12];
  ASSERT_TRUE(ReadRows(dir + "/calib.txt", 0, P0, "P0:"));
  ASSERT_TRUE(ReadRows(dir + "/calib.txt", 0, P1, "P1:"));
  ASSERT_TRUE(ReadRows(dir + "/poses.txt", 0, G0, nullptr));
  ASSERT_TRUE(ReadRows(dir + "/poses.txt", 1, G1, nullptr));
  auto pose = [](const double g[12]) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() << g[0], g[1], g[2], g[4], g[5], g[6], g[8], g[9], g[10];
    T.translation() << g[3], g[7], g[11];
    return T;
  };
  const Eigen::Isometry3d T_prev_curr_gt = pose(G0).inverse() * pose(G1);

  auto det = MakeFastGridDetector();
  auto sm = MakeBriefStereoMatcher();
  ASSERT_TRUE(det.ok() && sm.ok());
  StereoCamera cam;
  FrameState frames[2];
  for (int k = 0; k < 2; ++k) {
    char name[32];
    std::snprintf(name, sizeof(name), "/%06d.png", k);
    const cv::Mat l = cv::imread(dir + "/image_0" + name, cv::IMREAD_GRAYSCALE);
    const cv::Mat r = cv::imread(dir + "/image_1" + name, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(l.empty() || r.empty());
    cam.fx = P0[0];
    cam.cx = P0[2];
    cam.fy = P0[5];
    cam.cy = P0[6];
    cam.baseline = -P1[3] / P1[0];
    cam.width = l.cols;
    cam.height = l.rows;
    FrameState& f = frames[k];
    f.left_pyramid = {l};
    f.right_pyramid = {r};
    const int warm = k == 0 ? 4 : 1;  // frame 0: let the thresholds settle
    for (int i = 0; i < warm; ++i) {
      ASSERT_TRUE((*det)->Detect({l}, ImageSide::kLeft, {}, &f.left_features).ok());
      ASSERT_TRUE((*det)->Detect({r}, ImageSide::kRight, {}, &f.right_features).ok());
    }
    ASSERT_TRUE((*sm)->Match(f, cam, f.left_features, &f.stereo).ok());
  }
  auto rej = MakeRansacFRejector();
  ASSERT_TRUE(rej.ok());
  for (const bool predicted : {false, true}) {
    auto tr = Make();
    TrackingInput in;
    in.prev = &frames[0];
    in.curr = &frames[1];
    in.camera = &cam;
    if (predicted) in.T_prev_curr_predicted = T_prev_curr_gt;
    TrackingOutput out;
    auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(tr->Track(in, &out).ok());
    const double track_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::vector<StereoFeature> p, c;
    for (const TemporalMatch& m : out.matches) {
      p.push_back(frames[0].stereo[m.prev]);
      c.push_back(frames[1].stereo[m.curr]);
    }
    std::vector<std::uint8_t> mask(p.size(), 1);
    RejectionInput rin{&p, &c, &cam, nullptr};
    t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE((*rej)->Reject(rin, &mask).ok());
    const double rej_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    // Agreement with the ground-truth motion: reproject the current 3-D point
    // into the previous left image.
    int good_matches = 0, good_inliers = 0, inliers = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Eigen::Vector3d q = T_prev_curr_gt * c[i].p_cam;
      const bool good = q.z() > 0 && (cam.ProjectLeft(q) - p[i].left.uv).norm() < 3.0;
      good_matches += good;
      inliers += mask[i];
      good_inliers += good && mask[i];
    }
    const auto& st = (*rej)->stats();
    std::printf("KITTI 0->1 (%s box): stereo %zu / %zu, temporal matches %zu (%d agree with GT "
                "< 3 px), RANSAC-F inliers %d (%d agree; per combination %d %d %d %d), "
                "track %.2f ms, ransac %.2f ms\n",
                predicted ? "GT-predicted" : "identity", frames[0].stereo.size(),
                frames[1].stereo.size(), p.size(), good_matches, inliers, good_inliers,
                st.inliers[0], st.inliers[1], st.inliers[2], st.inliers[3], track_ms, rej_ms);
    EXPECT_GT(inliers, 50);
    EXPECT_GE(static_cast<double>(good_inliers) / inliers,
              static_cast<double>(good_matches) / p.size()) << "RANSAC-F must not make it worse";
    // Mismatches ALONG epipolar lines cannot be seen by any F test; the GT
    // check also suffers from the depth error of far points. Measured: ~90%.
    EXPECT_GT(static_cast<double>(good_inliers) / inliers, 0.85);
  }
}

}  // namespace
}  // namespace vo

namespace vo {
namespace {

// A smooth random texture, for the patch refinement tests.
cv::Mat Texture(int w, int h, unsigned seed) {
  cv::Mat img = testing::RandomShapes(w, h, seed);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.2);
  return img;
}

// View of `wide` shifted by (dx, dy) px (bilinear), 640 x 480.
cv::Mat View(const cv::Mat& wide, double dx, double dy) {
  cv::Mat out;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 60 + dx, 0, 1, 20 + dy);
  cv::warpAffine(wide, out, m, cv::Size(640, 480), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
  return out;
}

// One frame of a fronto-parallel plane at `disparity` px, the view moved by (dx, dy).
void PlaneFrame(const cv::Mat& wide, double dx, double dy, FrameState* f,
                double disparity = 20.0) {
  auto det = MakeFastGridDetector();
  auto sm = MakeBriefStereoMatcher();
  ASSERT_TRUE(det.ok() && sm.ok());
  const cv::Mat l = View(wide, dx, dy), r = View(wide, dx + disparity, dy);
  f->left_pyramid = {l};
  f->right_pyramid = {r};
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE((*det)->Detect({l}, ImageSide::kLeft, {}, &f->left_features).ok());
    ASSERT_TRUE((*det)->Detect({r}, ImageSide::kRight, {}, &f->right_features).ok());
  }
  ASSERT_TRUE((*sm)->Match(*f, Cam(), f->left_features, &f->stereo).ok());
}

// Median distance of the matched (and re-measured) image motion from `shift`;
// 1e9 without matches.
double MedianMotionError(const FrameState& prev, const FrameState& curr, const TrackingOutput& out,
                         const Eigen::Vector2d& shift) {
  std::vector<double> e;
  for (std::size_t k = 0; k < out.matches.size(); ++k) {
    Eigen::Vector2d c = curr.stereo[out.matches[k].curr].left.uv;
    if (k < out.curr_offset.size()) c += out.curr_offset[k];
    e.push_back((c - prev.stereo[out.matches[k].prev].left.uv - shift).norm());
  }
  if (e.empty()) return 1e9;
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  return e[e.size() / 2];
}

// refine "patch": the image moves by a fractional (3.4, -1.3) px between the
// frames; the FAST corners of both frames sit on the pixel grid, so the raw
// matched displacement is off by ~0.3-0.5 px, the refined one by hundredths.
TEST(BriefTemporal, PatchRefinementRecoversAFractionalImageMotion) {
  const cv::Mat wide = Texture(760, 520, 9);
  const Eigen::Vector2d shift(-3.4, 1.3);  // the view moves by +(3.4, -1.3): content by -that
  FrameState prev, curr;
  PlaneFrame(wide, 0.0, 0.0, &prev);
  PlaneFrame(wide, 3.4, -1.3, &curr);
  const StereoCamera cam = Cam();
  auto median_error = [&](const std::string& refine, int level, std::size_t* n, std::size_t* offsets) {
    BriefTemporalOptions o;
    o.refine = refine;
    auto tr = Make(o);
    curr.left_features.level = level;
    TrackingInput in;
    in.prev = &prev;
    in.curr = &curr;
    in.camera = &cam;
    TrackingOutput out;
    EXPECT_TRUE(tr->Track(in, &out).ok());
    *n = out.matches.size();
    *offsets = out.curr_offset.size();
    curr.left_features.level = 0;
    return MedianMotionError(prev, curr, out, shift);
  };
  std::size_t n_none = 0, n_patch = 0, n_auto0 = 0, n_auto1 = 0, o_none = 0, o_patch = 0,
              o_auto0 = 0, o_auto1 = 0;
  const double e_none = median_error("none", 0, &n_none, &o_none);
  const double e_patch = median_error("patch", 0, &n_patch, &o_patch);
  const double e_auto0 = median_error("auto", 0, &n_auto0, &o_auto0);
  const double e_auto1 = median_error("auto", 1, &n_auto1, &o_auto1);
  std::printf("fractional image motion: median error %.3f px as matched (%zu), %.3f px refined (%zu)\n",
              e_none, n_none, e_patch, n_patch);
  ASSERT_GT(n_none, 200u);
  EXPECT_EQ(o_none, 0u);
  EXPECT_GT(e_none, 0.25);
  EXPECT_EQ(o_patch, n_patch);
  EXPECT_LT(e_patch, 0.1);  // both views resampled bilinearly: not exact
  EXPECT_GT(n_patch, 0.9 * n_none);
  // auto: the thesis on level-0 features, the refinement on coarser ones.
  EXPECT_EQ(o_auto0, 0u);
  EXPECT_EQ(e_auto0, e_none);
  EXPECT_EQ(o_auto1, n_auto1);
  EXPECT_EQ(e_auto1, e_patch);
  // lk: Lucas-Kanade from the matched corner, every match refined; closer than
  // the parabola, which the grid pulls (measured 0.016 against 0.075 px; the
  // views are bilinear resamplings, so neither is exact).
  std::size_t n_lk = 0, o_lk = 0;
  const double e_lk = median_error("lk", 0, &n_lk, &o_lk);
  std::printf("lk: median error %.3f px (%zu matches)\n", e_lk, n_lk);
  EXPECT_EQ(o_lk, n_lk);
  EXPECT_LT(e_lk, 0.04);
  EXPECT_LT(e_lk, 0.5 * e_patch);
  EXPECT_GT(n_lk, 0.9 * n_none);
}

// A tracking input between two plane frames whose prediction says only how far
// the camera moved (`step` m along z) and where that came from.
TrackingInput StepInput(const FrameState& prev, const FrameState& curr, const StereoCamera& cam,
                        double step, PredictionSource source) {
  TrackingInput in;
  in.prev = &prev;
  in.curr = &curr;
  in.camera = &cam;
  in.T_prev_curr_predicted.translation() = Eigen::Vector3d(0.0, 0.0, step);
  in.prediction_source = source;
  return in;
}

// slow_refine: the re-measurement runs on frames whose measured predicted
// step is shorter than slow_step (a stop), whatever `refine` says, and not on
// faster frames or on a zero-motion guess.
TEST(BriefTemporal, SlowRefineRunsOnlyBelowTheStep) {
  const cv::Mat wide = Texture(760, 520, 9);
  const Eigen::Vector2d shift(-3.4, 1.3);
  FrameState prev, curr;
  PlaneFrame(wide, 0.0, 0.0, &prev);
  PlaneFrame(wide, 3.4, -1.3, &curr);
  const StereoCamera cam = Cam();
  auto run = [&](double predicted_step, PredictionSource source, std::size_t* n,
                 double* median_error) {
    BriefTemporalOptions o;
    o.use_prediction = false;  // the prediction only decides the re-measurement here
    o.slow_refine = "lk";
    o.slow_step = 0.05;
    auto tr = Make(o);
    TrackingOutput out;
    EXPECT_TRUE(tr->Track(StepInput(prev, curr, cam, predicted_step, source), &out).ok());
    *n = out.matches.size();
    *median_error = MedianMotionError(prev, curr, out, shift);
    return out.curr_offset.size();
  };
  std::size_t n_slow = 0, n_fast = 0, n_guess = 0;
  double e_slow = 0, e_fast = 0, e_guess = 0;
  const std::size_t o_slow = run(0.01, PredictionSource::kConstantVelocity, &n_slow, &e_slow);
  const std::size_t o_fast = run(0.5, PredictionSource::kConstantVelocity, &n_fast, &e_fast);
  // A zero-motion guess (first frame, recovery) says nothing about the speed.
  const std::size_t o_guess = run(0.0, PredictionSource::kZeroMotion, &n_guess, &e_guess);
  EXPECT_EQ(o_guess, 0u);
  std::printf("slow frame: %zu offsets of %zu, median error %.3f px; fast frame: %zu offsets, %.3f px\n",
              o_slow, n_slow, e_slow, o_fast, e_fast);
  ASSERT_GT(n_fast, 200u);
  EXPECT_EQ(o_slow, n_slow);
  EXPECT_LT(e_slow, 0.04);
  EXPECT_EQ(o_fast, 0u);
  EXPECT_GT(e_fast, 0.25);
  BriefTemporalOptions bad;
  bad.slow_refine = "bicubic";
  EXPECT_FALSE(MakeBriefTemporalTracker(bad).ok());
  bad.slow_refine = "lk";
  bad.slow_step = 0.0;
  EXPECT_FALSE(MakeBriefTemporalTracker(bad).ok());
}

// refine_right: the plane comes closer by a fraction of a pixel of disparity
// (20 -> 20.35 px) while the left view stays; the current corners sit on the
// pixel grid, so the current disparity as matched is off by ~0.35 px; with the
// right patch re-found too (curr_right_offset) it is off by hundredths. "slow"
// runs only on a slow measured step, "all" on every re-measured frame.
TEST(BriefTemporal, RefineRightMeasuresTheRightImagesOwnMotion) {
  const cv::Mat wide = Texture(760, 520, 9);
  const double true_disparity = 20.35;
  FrameState prev, curr;
  PlaneFrame(wide, 0.0, 0.0, &prev);
  PlaneFrame(wide, 0.0, 0.0, &curr, true_disparity);
  const StereoCamera cam = Cam();
  struct Result {
    std::size_t matches = 0, right_offsets = 0;
    double median_disparity_error = 1e9;
  };
  auto run = [&](const std::string& refine_right, const std::string& refine, double step) {
    BriefTemporalOptions o;
    o.use_prediction = false;
    o.refine = refine;
    o.slow_refine = "lk";
    o.refine_right = refine_right;
    auto tr = Make(o);
    TrackingOutput out;
    EXPECT_TRUE(
        tr->Track(StepInput(prev, curr, cam, step, PredictionSource::kConstantVelocity), &out)
            .ok());
    Result r;
    r.matches = out.matches.size();
    r.right_offsets = out.curr_right_offset.size();
    std::vector<double> e;
    for (std::size_t k = 0; k < out.matches.size(); ++k) {
      const StereoFeature& q = curr.stereo[out.matches[k].curr];
      Eigen::Vector2d l = q.left.uv, rr = q.right.uv;
      if (k < out.curr_offset.size()) l += out.curr_offset[k], rr += out.curr_offset[k];
      if (k < out.curr_right_offset.size()) rr += out.curr_right_offset[k] - out.curr_offset[k];
      e.push_back(std::abs(l.x() - rr.x() - true_disparity));
    }
    if (!e.empty()) {
      std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
      r.median_disparity_error = e[e.size() / 2];
    }
    return r;
  };
  const Result none = run("none", "none", 0.01);
  const Result slow = run("slow", "none", 0.01);
  const Result slow_fast = run("slow", "patch", 0.5);
  const Result all_fast = run("all", "patch", 0.5);
  std::printf("current disparity, median error: %.3f px as matched, %.3f px with the right "
              "re-found (%zu of %zu)\n",
              none.median_disparity_error, slow.median_disparity_error, slow.right_offsets,
              slow.matches);
  ASSERT_GT(none.matches, 200u);
  EXPECT_EQ(none.right_offsets, 0u);
  EXPECT_GT(none.median_disparity_error, 0.25);
  EXPECT_EQ(slow.right_offsets, slow.matches);
  EXPECT_GT(slow.matches, 0.9 * none.matches);
  EXPECT_LT(slow.median_disparity_error, 0.05);
  EXPECT_EQ(slow_fast.right_offsets, 0u);  // refined (patch), but not a slow step
  EXPECT_EQ(all_fast.right_offsets, all_fast.matches);
  EXPECT_LT(all_fast.median_disparity_error, 0.15);
  BriefTemporalOptions bad;
  bad.refine_right = "left";
  EXPECT_FALSE(MakeBriefTemporalTracker(bad).ok());
}

// The stage entry point refuses offsets that do not fit the matches.
class BadOffsetTracker final : public Tracker {
 public:
  explicit BadOffsetTracker(int mode) : mode_(mode) {}
  std::string name() const override { return "bad_offset"; }
  void WriteOptions(cv::FileStorage*) const override {}
  TrackerMode mode() const override { return TrackerMode::kMatchStereoFeatures; }

 private:
  Status DoTrack(const TrackingInput& in, TrackingOutput* out) override {
    out->matches.push_back({0, 0});
    if (mode_ == 0) out->curr_offset.assign(2, Eigen::Vector2d::Zero());  // wrong size
    if (mode_ == 1) out->curr_offset.assign(1, Eigen::Vector2d(40.0, 0.0));  // too far
    if (mode_ == 2) out->curr_offset.assign(1, Eigen::Vector2d(0.3, -0.2));  // fine
    if (mode_ == 3) out->curr_right_offset.assign(1, Eigen::Vector2d(0.3, -0.2));  // no left
    if (mode_ == 4) {  // right of the wrong size
      out->curr_offset.assign(1, Eigen::Vector2d(0.3, -0.2));
      out->curr_right_offset.assign(2, Eigen::Vector2d(0.3, -0.2));
    }
    if (mode_ == 5) {  // fine
      out->curr_offset.assign(1, Eigen::Vector2d(0.3, -0.2));
      out->curr_right_offset.assign(1, Eigen::Vector2d(0.1, -0.2));
    }
    return OkStatus();
  }
  int mode_;
};

TEST(BriefTemporal, TrackerOffsetsAreChecked) {
  const cv::Mat wide = Texture(760, 520, 4);
  FrameState prev, curr;
  PlaneFrame(wide, 0.0, 0.0, &prev);
  PlaneFrame(wide, 1.0, 0.0, &curr);
  ASSERT_FALSE(prev.stereo.empty());
  const StereoCamera cam = Cam();
  for (int mode = 0; mode < 6; ++mode) {
    BadOffsetTracker t(mode);
    TrackingInput in;
    in.prev = &prev;
    in.curr = &curr;
    in.camera = &cam;
    TrackingOutput out;
    const Status s = t.Track(in, &out);
    EXPECT_EQ(s.ok(), mode == 2 || mode == 5) << mode << ": " << s.message();
    if (!s.ok()) {
      const char* field = mode >= 3 ? "curr_right_offset" : "curr_offset";
      EXPECT_NE(s.message().find(field), std::string::npos) << s.message();
    }
  }
}

}  // namespace
}  // namespace vo
