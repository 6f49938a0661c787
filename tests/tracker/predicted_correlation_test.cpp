// vo-test-libs: vo_core vo_correlation vo_geometry_so3 vo_tracker_predicted_correlation vo_tracker_normal_equations vo_tracker_warp_residuals
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Tests of the JPL predicted-correlation tracker (Doc 6.5 p.20-23) on an exact
// synthetic scene: a textured plane at depth Z (fronto-parallel in the
// previous camera) seen from two poses. The previous left image is a crop of
// the texture; the current one is the texture warped by the plane-induced
// homography H_prev_curr = K (R + t n_c^T / d_c) K^-1, so the true motion of
// every pixel is known exactly. (The tracker reads only left pyramids; the
// right pyramid is a copy of the left to satisfy the frame checks.)
#include "vo/tracker/predicted_correlation.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "vo/frame_state.h"
#include "vo/geometry/so3.h"

namespace vo {
namespace {

constexpr int kPad = 120;

struct Scene {
  StereoCamera cam;
  double depth = 2.0;  // m, plane Z = depth in the previous camera
  cv::Mat texture;     // (H + 2 pad) x (W + 2 pad)

  explicit Scene(int seed = 3) {
    cam.fx = cam.fy = 420.0;
    cam.cx = 159.5;
    cam.cy = 119.5;
    cam.baseline = 0.12;
    cam.width = 320;
    cam.height = 240;
    cv::RNG rng(static_cast<std::uint64_t>(seed));
    cv::Mat t(cam.height + 2 * kPad, cam.width + 2 * kPad, CV_32FC1);
    rng.fill(t, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(t, t, cv::Size(0, 0), 2.0);
    cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
    t.convertTo(texture, CV_8UC1);
  }

  cv::Mat PrevImage() const {
    return texture(cv::Rect(kPad, kPad, cam.width, cam.height)).clone();
  }

  // Current image for the camera at T_prev_curr (p_prev = R p_curr + t).
  cv::Mat CurrImage(const Eigen::Isometry3d& T_prev_curr) const {
    const Eigen::Matrix3d R = T_prev_curr.linear();
    const Eigen::Vector3d t = T_prev_curr.translation();
    const Eigen::Vector3d n_p(0, 0, 1);
    const Eigen::Vector3d n_c = R.transpose() * n_p;
    const double d_c = depth - n_p.dot(t);
    const Eigen::Matrix3d K = cam.K();
    Eigen::Matrix3d H = K * (R + t * n_c.transpose() / d_c) * K.inverse();
    Eigen::Matrix3d shift = Eigen::Matrix3d::Identity();
    shift(0, 2) = kPad;
    shift(1, 2) = kPad;
    H = shift * H;  // current pixel -> texture pixel
    cv::Mat M(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) M.at<double>(r, c) = H(r, c);
    cv::Mat out;
    cv::warpPerspective(texture, out, M, cv::Size(cam.width, cam.height),
                        cv::INTER_CUBIC | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
    return out;
  }

  Eigen::Vector3d PointAt(const Eigen::Vector2d& uv) const {
    return Eigen::Vector3d((uv.x() - cam.cx) / cam.fx * depth, (uv.y() - cam.cy) / cam.fy * depth,
                           depth);
  }
};

FrameState MakeFrame(const cv::Mat& img, int levels, double noise_sigma = 0.0, int seed = 1) {
  cv::Mat im = img;
  if (noise_sigma > 0.0) {
    cv::Mat f;
    img.convertTo(f, CV_32F);
    cv::Mat n(img.size(), CV_32F);
    cv::RNG rng(static_cast<std::uint64_t>(seed));
    rng.fill(n, cv::RNG::NORMAL, 0.0, noise_sigma);
    f += n;
    f.convertTo(im, CV_8UC1);  // saturating, rounding
  }
  FrameState fs;
  BuildPyramid(im, levels, &fs.left_pyramid);
  BuildPyramid(im, levels, &fs.right_pyramid);
  return fs;
}

StereoFeature MakeFeature(const Scene& s, const Eigen::Vector2d& uv, int id) {
  StereoFeature f;
  f.left.uv = uv;
  f.p_cam = s.PointAt(uv);
  f.covariance = Eigen::Vector3d(1e-4, 1e-4, 4e-3).asDiagonal();
  f.track_id = id;
  f.left.track_id = id;
  return f;
}

std::vector<StereoFeature> GridFeatures(const Scene& s, int margin = 30, int step = 20) {
  std::vector<StereoFeature> out;
  int id = 0;
  for (int v = margin; v <= s.cam.height - margin; v += step)
    for (int u = margin; u <= s.cam.width - margin; u += step)
      out.push_back(MakeFeature(s, Eigen::Vector2d(u, v), id++));
  return out;
}

Eigen::Isometry3d Pose(const Eigen::Vector3d& rot, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ExpSO3(rot);
  T.translation() = t;
  return T;
}

struct Stats {
  int trackable = 0;      // truth at least 12 px inside the current image
  int tracked = 0;        // output features among the trackable ones
  int output = 0;         // all output features
  int wrong = 0;          // output features more than 1 px from the truth
  int above_02 = 0;       // tracked trackable features more than 0.2 px off
  double mean_error = 0;  // over tracked trackable features, px
  double mean_nees = 0;   // e^T Sigma^-1 e
  double ms = 0;          // Track() wall time
  double SuccessRate() const { return trackable ? double(tracked) / trackable : 0.0; }
};

Stats RunTracker(const Scene& s, const PredictedCorrelationOptions& opt, const FrameState& prev,
          const FrameState& curr, const Eigen::Isometry3d& T_true,
          const Eigen::Isometry3d& T_pred, const Matrix6d& pred_cov) {
  Stats st;
  auto tracker_or = MakePredictedCorrelationTracker(opt);
  EXPECT_TRUE(tracker_or.ok()) << tracker_or.status().ToString();
  if (!tracker_or.ok()) return st;
  Tracker& tracker = **tracker_or;
  TrackingInput in;
  in.prev = &prev;
  in.curr = &curr;
  in.camera = &s.cam;
  in.T_prev_curr_predicted = T_pred;
  in.prediction_covariance = pred_cov;
  in.prediction_source = vo::PredictionSource::kPrior;
  TrackingOutput out;
  const auto t0 = std::chrono::steady_clock::now();
  const Status status = tracker.Track(in, &out);
  st.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(status.ok()) << status.ToString();
  EXPECT_EQ(out.matches.size(), out.curr_left.size());
  const Eigen::Isometry3d T_curr_prev = T_true.inverse();
  std::vector<Eigen::Vector2d> truth(prev.stereo.size());
  std::vector<bool> trackable(prev.stereo.size(), false);
  for (std::size_t i = 0; i < prev.stereo.size(); ++i) {
    const Eigen::Vector3d p = T_curr_prev * prev.stereo[i].p_cam;
    if (p.z() <= 0) continue;
    truth[i] = s.cam.ProjectLeft(p);
    trackable[i] = truth[i].x() >= 12 && truth[i].y() >= 12 && truth[i].x() <= s.cam.width - 13 &&
                   truth[i].y() <= s.cam.height - 13;
    st.trackable += trackable[i] ? 1 : 0;
  }
  double sum_e = 0, sum_nees = 0;
  for (std::size_t j = 0; j < out.matches.size(); ++j) {
    const int i = out.matches[j].prev;
    EXPECT_GE(i, 0);
    if (i < 0 || i >= static_cast<int>(prev.stereo.size())) continue;
    const Feature2D& f = out.curr_left[j];
    EXPECT_TRUE(f.uv.allFinite());
    EXPECT_TRUE(f.covariance.allFinite());
    EXPECT_GT(f.covariance.determinant(), 0.0);
    EXPECT_EQ(f.track_id, prev.stereo[static_cast<std::size_t>(i)].track_id);
    ++st.output;
    const Eigen::Vector2d e = f.uv - truth[static_cast<std::size_t>(i)];
    if (e.norm() > 1.0) ++st.wrong;
    if (!trackable[static_cast<std::size_t>(i)]) continue;
    ++st.tracked;
    sum_e += e.norm();
    if (e.norm() > 0.2) ++st.above_02;
    sum_nees += e.dot(f.covariance.inverse() * e);
  }
  if (st.tracked > 0) {
    st.mean_error = sum_e / st.tracked;
    st.mean_nees = sum_nees / st.tracked;
  }
  return st;
}

Matrix6d Cov(double sr, double st) {
  Matrix6d c = Matrix6d::Zero();
  c.diagonal() << sr * sr, sr * sr, sr * sr, st * st, st * st, st * st;
  return c;
}

void Print(const std::string& what, const Stats& st) {
  std::cout << "[predicted_correlation] " << what << ": success " << st.tracked << "/"
            << st.trackable << " (" << 100.0 * st.SuccessRate() << "%), mean error "
            << st.mean_error << " px, mean NEES " << st.mean_nees << ", >0.2px " << st.above_02 << ", wrong(>1px) " << st.wrong
            << "/" << st.output << ", " << (st.output ? 100.0 * st.ms / st.output : 0.0)
            << " ms per 100 features (indicative)\n";
}

PredictedCorrelationOptions WithRefine(const std::string& r) {
  PredictedCorrelationOptions o;
  o.refine = r;
  return o;
}

// ----------------------------------------------------------------------------

TEST(PredictedCorrelationOptions, ValidateAndFactory) {
  PredictedCorrelationOptions o;
  EXPECT_TRUE(o.Validate().ok());
  auto t = MakePredictedCorrelationTracker(o);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ((*t)->name(), "predicted_correlation");
  EXPECT_EQ((*t)->mode(), TrackerMode::kTrackIntoLeft);
  EXPECT_EQ((*t)->RequiredPyramidLevels(), 3);

  auto bad = [](auto mutate) {
    PredictedCorrelationOptions b;
    mutate(b);
    return !MakePredictedCorrelationTracker(b).ok();
  };
  EXPECT_TRUE(bad([](auto& b) { b.template_size = 10; }));
  EXPECT_TRUE(bad([](auto& b) { b.template_size = 3; }));
  EXPECT_TRUE(bad([](auto& b) { b.levels = {0, 1}; }));
  EXPECT_TRUE(bad([](auto& b) { b.levels = {}; }));
  EXPECT_TRUE(bad([](auto& b) { b.levels = {9, 0}; }));
  EXPECT_TRUE(bad([](auto& b) { b.refine = "projective"; }));
  EXPECT_TRUE(bad([](auto& b) { b.min_score = {}; }));
  EXPECT_TRUE(bad([](auto& b) { b.min_score = {1.5}; }));
  EXPECT_TRUE(bad([](auto& b) { b.refine_levels = {3}; }));
  EXPECT_TRUE(bad([](auto& b) { b.refine_levels = {0, 1}; }));
  EXPECT_TRUE(bad([](auto& b) { b.max_search_half = 3; }));
  EXPECT_TRUE(bad([](auto& b) { b.sigma_multiplier = 0.0; }));
  EXPECT_TRUE(bad([](auto& b) { b.min_noise_sigma = std::numeric_limits<double>::quiet_NaN(); }));
  EXPECT_FALSE(bad([](auto& b) { b.min_score = {0.8}; }));
  EXPECT_FALSE(bad([](auto& b) { b.refine = "affine"; }));
  EXPECT_FALSE(bad([](auto& b) {
    b.refine = "none";
    b.refine_levels = {};
  }));
  const Status st = [] {
    PredictedCorrelationOptions b;
    b.refine = "x";
    return MakePredictedCorrelationTracker(b).status();
  }();
  EXPECT_NE(st.message().find("refine"), std::string::npos) << st.message();

  cv::FileStorage fs("out.yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "tracker" << "{";
  (*t)->WriteOptions(&fs);
  fs << "}";
  const std::string yaml = fs.releaseAndGetString();
  EXPECT_NE(yaml.find("refine: homography"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("template_size: 11"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("levels"), std::string::npos) << yaml;
}

class PredictedCorrelationScene : public ::testing::Test {
 protected:
  Scene scene_;
  FrameState prev_;
  void SetUp() override {
    prev_ = MakeFrame(scene_.PrevImage(), 3);
    prev_.stereo = GridFeatures(scene_);
  }
  Stats Track(const PredictedCorrelationOptions& opt, const Eigen::Isometry3d& T_true,
              const Eigen::Isometry3d& T_pred, const Matrix6d& cov, double noise = 0.0) {
    FrameState curr = MakeFrame(scene_.CurrImage(T_true), 3, noise, 11);
    FrameState prev = prev_;
    if (noise > 0.0) {
      prev = MakeFrame(scene_.PrevImage(), 3, noise, 12);
      prev.stereo = prev_.stereo;
    }
    return RunTracker(scene_, opt, prev, curr, T_true, T_pred, cov);
  }
};

// Small general motion, exact prediction: every mode tracks accurately.
TEST_F(PredictedCorrelationScene, ModerateMotionNoiseFree) {
  const Eigen::Isometry3d T = Pose({0.005, 0.03, 0.01}, {0.06, 0.02, 0.05});
  for (const char* mode : {"none", "affine", "homography"}) {
    const Stats st = Track(WithRefine(mode), T, T, Cov(0.005, 0.02));
    Print(std::string("moderate motion, refine ") + mode, st);
    EXPECT_GE(st.trackable, 100);
    EXPECT_GE(st.SuccessRate(), 0.9) << mode;
    EXPECT_LT(st.mean_error, 0.1) << mode;
    EXPECT_EQ(st.wrong, 0) << mode;
  }
}

// Roll + yaw + forward motion: the patch is rotated and magnified (Doc 6.5
// p.22-23), which a translation-only correlator cannot follow; the local warp
// refinement must reduce the error.
TEST_F(PredictedCorrelationScene, PerspectiveDistortionRefinementHelps) {
  const Eigen::Isometry3d T = Pose({0.02, 0.03, 0.10}, {0.05, 0.0, 0.30});
  const Stats none = Track(WithRefine("none"), T, T, Cov(0.005, 0.02));
  const Stats affine = Track(WithRefine("affine"), T, T, Cov(0.005, 0.02));
  const Stats homography = Track(WithRefine("homography"), T, T, Cov(0.005, 0.02));
  Print("perspective, refine none", none);
  Print("perspective, refine affine", affine);
  Print("perspective, refine homography", homography);
  EXPECT_GE(none.SuccessRate(), 0.9);
  EXPECT_GE(homography.SuccessRate(), 0.9);
  EXPECT_GE(affine.SuccessRate(), 0.9);
  EXPECT_LT(homography.mean_error, 0.1);
  EXPECT_LT(homography.mean_error, 0.5 * none.mean_error);
  EXPECT_LT(affine.mean_error, 0.5 * none.mean_error);
  EXPECT_EQ(homography.wrong, 0);
}

// The LM's early exits (cost_tolerance, max_rejections; issue 17) end a level
// on a negligible decrease or after a couple of rejected steps: on the
// perspective and the noisy scene the refined positions stay as accurate as
// with the full iterations (measured: the mean errors agree to 1e-4 px,
// 0.0178 / 0.0614 px without / with 3 DN noise).
TEST_F(PredictedCorrelationScene, LmEarlyExitsKeepTheAccuracy) {
  const Eigen::Isometry3d T = Pose({0.02, 0.03, 0.10}, {0.05, 0.0, 0.30});
  PredictedCorrelationOptions quick = WithRefine("homography");
  quick.cost_tolerance = 1e-3;
  quick.max_rejections = 2;
  for (double noise : {0.0, 3.0}) {
    const Stats full = Track(WithRefine("homography"), T, T, Cov(0.005, 0.02), noise);
    const Stats fast = Track(quick, T, T, Cov(0.005, 0.02), noise);
    Print("perspective, noise " + std::to_string(noise) + ", full LM", full);
    Print("perspective, noise " + std::to_string(noise) + ", LM early exits", fast);
    EXPECT_GE(fast.SuccessRate(), full.SuccessRate() - 0.01) << noise;
    EXPECT_LT(fast.mean_error, full.mean_error + 0.01) << noise;
    EXPECT_EQ(fast.wrong, full.wrong) << noise;
  }
  auto bad = [](auto mutate) {
    PredictedCorrelationOptions b;
    mutate(b);
    return !MakePredictedCorrelationTracker(b).ok();
  };
  EXPECT_TRUE(bad([](auto& b) { b.cost_tolerance = 1.0; }));
  EXPECT_TRUE(bad([](auto& b) { b.cost_tolerance = -1e-3; }));
  EXPECT_TRUE(bad([](auto& b) { b.max_rejections = -1; }));
  EXPECT_TRUE(bad([](auto& b) { b.max_rejections = 201; }));
}

// Image noise: still accurate, and the reported covariance is of the right
// order (mean NEES of a 2-D error is 2 for a calibrated covariance).
TEST_F(PredictedCorrelationScene, NoisyImagesCovarianceOrder) {
  const Eigen::Isometry3d T = Pose({0.01, 0.03, 0.04}, {0.05, 0.02, 0.15});
  for (const char* mode : {"none", "homography"}) {
    const Stats st = Track(WithRefine(mode), T, T, Cov(0.005, 0.02), 3.0);
    Print(std::string("noise sigma 3, refine ") + mode, st);
    EXPECT_GE(st.SuccessRate(), 0.9) << mode;
    EXPECT_LT(st.mean_error, 0.35) << mode;
    EXPECT_GT(st.mean_nees, 0.2) << mode;
    EXPECT_LT(st.mean_nees, 20.0) << mode;
  }
}

// Identity prediction while the camera moved ~40 px worth: with the wide
// window of an uncertain prediction (the pipeline's identity default 0.1 rad,
// 1.5 m) it still tracks; with a confident (wrong) prediction the features are
// lost rather than matched wrongly.
TEST_F(PredictedCorrelationScene, BadPrediction) {
  const Eigen::Isometry3d T = Pose({0.0, 0.05, 0.0}, {0.10, 0.0, 0.0});
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const Stats wide = Track(WithRefine("homography"), T, I, Cov(0.1, 1.5));
  Print("identity prediction, wide window", wide);
  EXPECT_GE(wide.SuccessRate(), 0.9);
  EXPECT_LT(wide.mean_error, 0.1);
  EXPECT_LE(wide.wrong, wide.output / 50);

  const Stats narrow = Track(WithRefine("homography"), T, I, Matrix6d::Zero());
  Print("identity prediction, narrow window", narrow);
  EXPECT_LE(narrow.output, static_cast<int>(prev_.stereo.size()) / 5);  // mostly lost
  EXPECT_LE(narrow.wrong, static_cast<int>(prev_.stereo.size()) / 20);
}

TEST_F(PredictedCorrelationScene, BadInputNoCrash) {
  const Eigen::Isometry3d T = Pose({0.0, 0.01, 0.0}, {0.02, 0.0, 0.0});
  const FrameState curr = MakeFrame(scene_.CurrImage(T), 3);
  auto tracker = MakePredictedCorrelationTracker();
  ASSERT_TRUE(tracker.ok());
  TrackingInput in;
  in.curr = &curr;
  in.camera = &scene_.cam;
  in.T_prev_curr_predicted = T;
  in.prediction_covariance = Cov(0.005, 0.02);
  TrackingOutput out;

  // Empty prev.stereo: OK and empty.
  FrameState prev = MakeFrame(scene_.PrevImage(), 3);
  in.prev = &prev;
  ASSERT_TRUE((*tracker)->Track(in, &out).ok());
  EXPECT_TRUE(out.matches.empty());

  // Templates leaving the image, non-finite or absurd points, and one good
  // feature (index 5) that must survive.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  prev.stereo = {MakeFeature(scene_, {1.0, 1.0}, 0), MakeFeature(scene_, {318.0, 120.0}, 1),
                 MakeFeature(scene_, {160.0, 238.5}, 2), MakeFeature(scene_, {100.0, 100.0}, 3),
                 MakeFeature(scene_, {120.0, 80.0}, 4), MakeFeature(scene_, {160.0, 120.0}, 5),
                 MakeFeature(scene_, {-50.0, 120.0}, 6)};
  prev.stereo[3].p_cam = Eigen::Vector3d(nan, 0, 2);
  prev.stereo[4].p_cam = Eigen::Vector3d(1e30, 1e30, 1e-30);
  ASSERT_TRUE((*tracker)->Track(in, &out).ok());
  ASSERT_EQ(out.matches.size(), 1u);
  EXPECT_EQ(out.matches[0].prev, 5);

  // Prediction behind the camera: the camera moved 5 m through the plane.
  in.T_prev_curr_predicted = Pose({0, 0, 0}, {0, 0, 5.0});
  ASSERT_TRUE((*tracker)->Track(in, &out).ok());
  EXPECT_TRUE(out.matches.empty());

  // Non-finite prediction covariance: bad input, a Status.
  in.T_prev_curr_predicted = T;
  in.prediction_covariance(0, 0) = nan;
  EXPECT_FALSE((*tracker)->Track(in, &out).ok());
  in.prediction_covariance = Cov(0.005, 0.02);

  // Pyramids shallower than RequiredPyramidLevels(): a Status, no crash.
  FrameState shallow = MakeFrame(scene_.PrevImage(), 1);
  shallow.stereo = prev.stereo;
  in.prev = &shallow;
  const Status st = (*tracker)->Track(in, &out);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("pyramid"), std::string::npos) << st.message();

  // A tiny image (smaller than any template): everything simply lost.
  cv::Mat tiny(8, 8, CV_8UC1, cv::Scalar(100));
  FrameState tp = MakeFrame(tiny, 3), tc = MakeFrame(tiny, 3);
  StereoCamera small = scene_.cam;
  small.width = small.height = 8;
  small.cx = small.cy = 3.5;
  tp.stereo = {MakeFeature(scene_, {3.0, 3.0}, 0)};
  PredictedCorrelationOptions one_level;
  one_level.levels = {0};
  one_level.refine_levels = {0};
  auto t1 = MakePredictedCorrelationTracker(one_level);
  ASSERT_TRUE(t1.ok());
  in.prev = &tp;
  in.curr = &tc;
  in.camera = &small;
  ASSERT_TRUE((*t1)->Track(in, &out).ok());
  EXPECT_TRUE(out.matches.empty());
}

}  // namespace
}  // namespace vo
