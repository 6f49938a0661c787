// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Small but real stages used by the pipeline tests (they live in tests/, not in
// the library): OpenCV GFTT corners, LK optical flow for stereo and tracking,
// and an unweighted SVD (Kabsch) motion fit.
#pragma once

#include <memory>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "vo/detector.h"
#include "vo/motion_solver.h"
#include "vo/stereo_matcher.h"
#include "vo/tracker.h"

namespace vo {
namespace testing {

class GfttTestDetector final : public Detector {
 public:
  explicit GfttTestDetector(int max_corners = 300) : max_corners_(max_corners) {}
  std::string name() const override { return "test_gftt"; }
  void WriteOptions(cv::FileStorage* fs) const override { *fs << "max_corners" << max_corners_; }

 private:
  Status DoDetect(const std::vector<cv::Mat>& pyramid, ImageSide,
                  const std::vector<Feature2D>& retained, FeatureSet* out) override {
    cv::Mat mask(pyramid[0].size(), CV_8UC1, cv::Scalar(255));
    for (const Feature2D& f : retained) {
      cv::circle(mask, cv::Point(static_cast<int>(f.uv.x()), static_cast<int>(f.uv.y())), 10,
                 cv::Scalar(0), -1);
    }
    std::vector<cv::Point2f> corners;
    const int wanted = max_corners_ - static_cast<int>(retained.size());
    if (wanted <= 0) return OkStatus();
    cv::goodFeaturesToTrack(pyramid[0], corners, wanted, 0.01, 10, mask);
    for (const cv::Point2f& c : corners) {
      Feature2D f;
      f.uv = Eigen::Vector2d(c.x, c.y);
      out->features.push_back(f);
    }
    return OkStatus();
  }
  int max_corners_;
};

inline std::vector<cv::Point2f> ToPoints(const std::vector<Feature2D>& fs) {
  std::vector<cv::Point2f> pts;
  for (const Feature2D& f : fs) pts.emplace_back(static_cast<float>(f.uv.x()), static_cast<float>(f.uv.y()));
  return pts;
}

class LkTestStereoMatcher final : public StereoMatcher {
 public:
  std::string name() const override { return "test_lk_stereo"; }

 private:
  Status DoMatch(const FrameState& frame, const StereoCamera& camera, const FeatureSet& left,
                 std::vector<StereoFeature>* out) override {
    if (left.features.empty()) return OkStatus();
    std::vector<cv::Point2f> pl = ToPoints(left.features), pr;
    std::vector<unsigned char> ok;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(frame.left(), frame.right(), pl, pr, ok, err, cv::Size(21, 21), 3);
    for (std::size_t i = 0; i < pl.size(); ++i) {
      if (!ok[i] || std::abs(pr[i].y - pl[i].y) > 1.0f) continue;
      StereoFeature s;
      s.left = left.features[i];
      s.right.uv = Eigen::Vector2d(pr[i].x, pr[i].y);
      if (!camera.Triangulate(s.left.uv, s.right.uv, &s.p_cam) || s.p_cam.z() > 100) continue;
      s.covariance = Eigen::Matrix3d::Identity() * 1e-4 * s.p_cam.z() * s.p_cam.z();
      s.left_index = static_cast<int>(i);
      out->push_back(s);
    }
    return OkStatus();
  }
};

class LkTestTracker final : public Tracker {
 public:
  std::string name() const override { return "test_lk_tracker"; }
  TrackerMode mode() const override { return TrackerMode::kTrackIntoLeft; }

 private:
  Status DoTrack(const TrackingInput& in, TrackingOutput* out) override {
    std::vector<Feature2D> prev_left;
    for (const StereoFeature& s : in.prev->stereo) prev_left.push_back(s.left);
    if (prev_left.empty()) return OkStatus();
    std::vector<cv::Point2f> p0 = ToPoints(prev_left), p1;
    std::vector<unsigned char> ok;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(in.prev->left(), in.curr->left(), p0, p1, ok, err, cv::Size(21, 21), 3);
    const cv::Size size = in.curr->left().size();
    for (std::size_t i = 0; i < p0.size(); ++i) {
      if (!ok[i] || p1[i].x < 10 || p1[i].y < 10 || p1[i].x > size.width - 11 ||
          p1[i].y > size.height - 11) {
        continue;
      }
      Feature2D f;
      f.uv = Eigen::Vector2d(p1[i].x, p1[i].y);
      out->curr_left.push_back(f);
      out->matches.push_back({static_cast<int>(i), -1});
    }
    return OkStatus();
  }
};

/// Unweighted Kabsch fit of p_prev = R p_curr + t.
class KabschTestSolver final : public MotionSolver {
 public:
  std::string name() const override { return "test_kabsch"; }
  ResidualSpace residual_space() const override { return ResidualSpace::kPoints3d; }

 private:
  Status DoSolve(const MotionProblem& pb, MotionEstimate* out) override {
    Eigen::Vector3d mp = Eigen::Vector3d::Zero(), mq = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t i = 0; i < pb.prev->size(); ++i) {
      if (!(*pb.inlier)[i]) continue;
      mp += (*pb.prev)[i].p_cam;
      mq += (*pb.curr)[i].p_cam;
      ++n;
    }
    if (n < 3) {
      out->failure_reason = "fewer than 3 points";
      return OkStatus();
    }
    mp /= n;
    mq /= n;
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < pb.prev->size(); ++i) {
      if (!(*pb.inlier)[i]) continue;
      H += ((*pb.curr)[i].p_cam - mq) * ((*pb.prev)[i].p_cam - mp).transpose();
    }
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
    const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
    out->T_prev_curr.linear() = R;
    out->T_prev_curr.translation() = mp - R * mq;
    out->success = true;
    out->num_inliers = n;
    return OkStatus();
  }
};

}  // namespace testing
}  // namespace vo
