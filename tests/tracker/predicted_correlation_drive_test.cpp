// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The JPL predicted-correlation tracker (Doc 6.5 p.20-23) on the synthetic
// street drive (issue 5: "the tracker follows features through the synthetic
// drive; its success rate and mean 2-D error are reported; the homography
// refinement improves the error").
//
// Per frame pair k -> k+1 of the drive: Förstner features of left image k; the
// 3-D point of each from the renderer's depth map (exact scene geometry, not a
// stereo estimate), with the covariance a 0.1 px stereo match would have; the
// truth in image k+1 is that point moved by the true motion and projected. The
// tracker gets the constant-velocity guess (the true motion of the previous
// pair) with the pipeline's default covariance (0.05 rad, 0.5 m). Counted:
//   trackable = truth at least 12 px inside image k+1 (template + margin),
//   success   = tracked trackable / trackable,
//   error     = |tracked − truth| over tracked trackable features,
//   wrong     = tracked features more than 2 px from the truth.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "vo/detector/forstner.h"
#include "vo/frame_state.h"
#include "vo/geometry/triangulation.h"
#include "vo/sim/world.h"
#include "vo/tracker/predicted_correlation.h"

namespace vo {
namespace {

constexpr int kPairs = 16;

struct DriveStats {
  long trackable = 0, tracked = 0, wrong = 0;
  double sum_err = 0, sum_err2 = 0, sum_nees = 0;
  std::vector<double> errors, nees;
  double Success() const { return trackable ? double(tracked) / trackable : 0.0; }
  double MeanError() const { return tracked ? sum_err / tracked : 0.0; }
  double RmsError() const { return tracked ? std::sqrt(sum_err2 / tracked) : 0.0; }
  double MeanNees() const { return tracked ? sum_nees / tracked : 0.0; }
  static double Median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  }
};

// Bilinear depth at uv; false near the sky or a depth edge (the 4 taps differ
// by more than 1 %), where the point of a subpixel feature is ambiguous.
bool DepthAt(const cv::Mat& depth, const Eigen::Vector2d& uv, double* z) {
  const int x0 = static_cast<int>(std::floor(uv.x())), y0 = static_cast<int>(std::floor(uv.y()));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= depth.cols || y0 + 1 >= depth.rows) return false;
  const double a = depth.at<float>(y0, x0), b = depth.at<float>(y0, x0 + 1);
  const double c = depth.at<float>(y0 + 1, x0), d = depth.at<float>(y0 + 1, x0 + 1);
  const double lo = std::min({a, b, c, d}), hi = std::max({a, b, c, d});
  if (!(lo > 0.0) || hi > 1.01 * lo) return false;
  const double fx = uv.x() - x0, fy = uv.y() - y0;
  *z = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
  return true;
}

class TrackerOnDrive : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto sc = sim::MakeScenario("drive", kPairs + 2);
    ASSERT_TRUE(sc.ok()) << sc.status().ToString();
    scenario_ = new sim::Scenario(std::move(*sc));
    for (int k = 0; k <= kPairs + 1; ++k) {
      cv::Mat img, depth;
      ASSERT_TRUE(sim::RenderView(*scenario_->world, scenario_->camera,
                                  scenario_->T_world_cam[static_cast<std::size_t>(k)],
                                  sim::RenderOptions(), 1000 + static_cast<std::uint64_t>(k), &img,
                                  &depth)
                      .ok());
      images_.push_back(img);
      depths_.push_back(depth);
    }
  }
  static void TearDownTestSuite() {
    delete scenario_;
    scenario_ = nullptr;
    images_.clear();
    depths_.clear();
  }

  static DriveStats Run(const PredictedCorrelationOptions& opt) {
    DriveStats st;
    const StereoCamera& cam = scenario_->camera;
    auto tracker = MakePredictedCorrelationTracker(opt);
    EXPECT_TRUE(tracker.ok());
    auto detector = MakeForstnerDetector();
    EXPECT_TRUE(detector.ok());
    if (!tracker.ok() || !detector.ok()) return st;
    const int levels = (*tracker)->RequiredPyramidLevels();
    for (int k = 1; k <= kPairs; ++k) {
      const auto& T = scenario_->T_world_cam;
      const Eigen::Isometry3d T_true = T[k].inverse() * T[k + 1];         // prev = k, curr = k+1
      const Eigen::Isometry3d T_guess = T[k - 1].inverse() * T[k];        // constant velocity
      FrameState prev, curr;
      BuildPyramid(images_[k], levels, &prev.left_pyramid);
      BuildPyramid(images_[k], levels, &prev.right_pyramid);
      BuildPyramid(images_[k + 1], levels, &curr.left_pyramid);
      BuildPyramid(images_[k + 1], levels, &curr.right_pyramid);
      FeatureSet fs;
      EXPECT_TRUE((*detector)->Detect(prev.left_pyramid, ImageSide::kLeft, {}, &fs).ok());
      for (std::size_t i = 0; i < fs.features.size(); ++i) {
        const Eigen::Vector2d uv = fs.features[i].uv;
        double z = 0;
        if (!DepthAt(depths_[k], uv, &z)) continue;
        StereoFeature sf;
        sf.left = fs.features[i];
        sf.p_cam = Eigen::Vector3d((uv.x() - cam.cx) / cam.fx * z, (uv.y() - cam.cy) / cam.fy * z, z);
        const Eigen::Vector2d right(uv.x() - cam.fx * cam.baseline / z, uv.y());
        if (!RectifiedTriangulationCovariance(cam, uv, right, 0.1, &sf.covariance)) continue;
        sf.track_id = static_cast<int>(prev.stereo.size());
        sf.left.track_id = sf.track_id;
        prev.stereo.push_back(sf);
      }
      TrackingInput in;
      in.prev = &prev;
      in.curr = &curr;
      in.camera = &cam;
      in.T_prev_curr_predicted = T_guess;
      in.prediction_covariance.setZero();
      in.prediction_covariance.diagonal() << 0.0025, 0.0025, 0.0025, 0.25, 0.25, 0.25;
      in.prediction_source = vo::PredictionSource::kConstantVelocity;
      TrackingOutput out;
      EXPECT_TRUE((*tracker)->Track(in, &out).ok());
      const Eigen::Isometry3d T_curr_prev = T_true.inverse();
      std::vector<int> found(prev.stereo.size(), -1);
      for (std::size_t j = 0; j < out.matches.size(); ++j) found[out.matches[j].prev] = static_cast<int>(j);
      for (std::size_t i = 0; i < prev.stereo.size(); ++i) {
        const Eigen::Vector3d p = T_curr_prev * prev.stereo[i].p_cam;
        if (p.z() <= 0.0) continue;
        const Eigen::Vector2d truth = cam.ProjectLeft(p);
        if (found[i] >= 0) {
          const Feature2D& f = out.curr_left[static_cast<std::size_t>(found[i])];
          if ((f.uv - truth).norm() > 2.0) ++st.wrong;
        }
        if (truth.x() < 12 || truth.y() < 12 || truth.x() > cam.width - 13 ||
            truth.y() > cam.height - 13) {
          continue;
        }
        ++st.trackable;
        if (found[i] < 0) continue;
        const Feature2D& f = out.curr_left[static_cast<std::size_t>(found[i])];
        const Eigen::Vector2d e = f.uv - truth;
        ++st.tracked;
        st.sum_err += e.norm();
        st.sum_err2 += e.squaredNorm();
        st.sum_nees += e.dot(f.covariance.inverse() * e);
        st.errors.push_back(e.norm());
        st.nees.push_back(e.dot(f.covariance.inverse() * e));
      }
    }
    return st;
  }

  static sim::Scenario* scenario_;
  static std::vector<cv::Mat> images_, depths_;
};

sim::Scenario* TrackerOnDrive::scenario_ = nullptr;
std::vector<cv::Mat> TrackerOnDrive::images_;
std::vector<cv::Mat> TrackerOnDrive::depths_;

TEST_F(TrackerOnDrive, SuccessRateAndTwoDErrorWithAndWithoutRefinement) {
  DriveStats by_mode[3];
  const char* modes[3] = {"none", "affine", "homography"};
  for (int m = 0; m < 3; ++m) {
    PredictedCorrelationOptions o;
    o.refine = modes[m];
    by_mode[m] = Run(o);
    DriveStats& st = by_mode[m];
    std::printf(
        "[drive tracker] refine %-10s %d pairs: success %ld/%ld = %.1f %%, mean 2-D error %.4f px "
        "(median %.4f, rms %.4f), NEES mean %.1f median %.2f (calibrated: 2, 1.39), wrong (> 2 px) "
        "%ld\n",
        modes[m], kPairs, st.tracked, st.trackable, 100.0 * st.Success(), st.MeanError(),
        DriveStats::Median(st.errors), st.RmsError(), st.MeanNees(), DriveStats::Median(st.nees),
        st.wrong);
  }
  // Measured (16 pairs, noise-free render, default Förstner 50 features):
  // success 84.5 % in every mode; mean error none 0.221 px, affine 0.152,
  // homography 0.167 (median 0.141 / 0.090 / 0.099); wrong 6 / 5 / 5 of 408.
  // NEES median 11.3 / 8.0 / 9.8 (1.39 if calibrated): the 2-D covariance is
  // ~3x too small in sigma here, since on noise-free images the residual only
  // sees quantisation, not the warp and aliasing errors that dominate.
  const DriveStats &none = by_mode[0], &affine = by_mode[1], &homography = by_mode[2];
  EXPECT_GT(none.trackable, 400);
  for (const DriveStats* st : {&none, &affine, &homography}) {
    EXPECT_GT(st->Success(), 0.75);
    EXPECT_LE(st->wrong, st->tracked / 50);  // <= 2 % off by more than 2 px
  }
  EXPECT_LT(homography.MeanError(), 0.85 * none.MeanError());
  EXPECT_LT(affine.MeanError(), 0.85 * none.MeanError());
  EXPECT_LT(DriveStats::Median(homography.errors), 0.8 * DriveStats::Median(none.errors));
}

}  // namespace
}  // namespace vo
