// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Shared helpers of the robustness tests: build a preset pipeline, run it on a
// (possibly faulted) list of frames, measure the trajectory error.
#pragma once

#include <sys/stat.h>

#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "vo/config.h"
#include "vo/geometry/so3.h"
#include "vo/pipeline.h"

namespace vo {
namespace robustness {

inline bool FileExists(const std::string& p) {
  struct stat st {};
  return stat(p.c_str(), &st) == 0;
}

/// Presets under test: jpl, johansson, and best when a colleague's
/// configs/best.yaml exists.
inline std::vector<std::string> Presets() {
  std::vector<std::string> p = {"jpl", "johansson"};
  if (FileExists(std::string(VO_SOURCE_DIR) + "/configs/best.yaml")) p.push_back("best");
  return p;
}

/// `threads`: PipelineBuilder::SetThreads (the presets run with 1).
inline StatusOr<Pipeline> BuildPreset(const std::string& preset, const StereoCamera& camera,
                                      int threads = 1) {
  VO_ASSIGN_OR_RETURN(ConfigNode root, ConfigNode::LoadFile(std::string(VO_SOURCE_DIR) +
                                                            "/configs/" + preset + ".yaml"));
  PipelineBuilder b;
  VO_RETURN_IF_ERROR(b.FromConfig(root));
  b.SetCamera(camera);
  b.SetThreads(threads);
  return b.Build();
}

/// One input frame with the pose its images were taken at (for a duplicated
/// or frozen frame: the pose of the content, see each test).
struct Sample {
  StereoFrame frame;
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  bool faulty = false;
};

struct RunResult {
  std::vector<MotionResult> results;
  double final_translation_error_m = 0.0;  ///< |t_est - t_gt| at the last frame
  double final_rotation_error_deg = 0.0;
  double path_length_m = 0.0;              ///< ground-truth distance travelled
};

inline double RotationDeg(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(R).angle() * 180.0 / M_PI;
}

inline double CovTrace(const MotionResult& r) { return r.covariance.trace(); }

/// The squared Mahalanobis distance of frame i's motion error (against the
/// samples' ground truth) under its own covariance; chi^2_6 if calibrated.
inline double SquaredMahalanobisError(const RunResult& run, const std::vector<Sample>& s,
                                      int i) {
  const MotionResult& r = run.results.at(static_cast<std::size_t>(i));
  const Eigen::Isometry3d gt = s.at(static_cast<std::size_t>(i - 1)).T_world_cam.inverse() *
                               s.at(static_cast<std::size_t>(i)).T_world_cam;
  const Vector6d e = RightPerturbationError(r.T_prev_curr, gt);
  return e.dot(r.covariance.ldlt().solve(e));
}

/// The presets whose configs set pipeline blur_floor (jpl keeps the seeds'
/// covariance, jpl.yaml).
inline bool HasBlurFloor(const std::string& preset) {
  return preset == "best" || preset == "johansson";
}

/// Runs `samples` through a fresh pipeline; every Process() must return OK.
inline RunResult Run(Pipeline* p, const std::vector<Sample>& samples) {
  RunResult out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    StereoFrame f = samples[i].frame;
    f.index = static_cast<std::int64_t>(i);
    auto r = p->Process(f);
    EXPECT_TRUE(r.ok()) << "frame " << i << ": " << r.status().ToString();
    if (!r.ok()) return out;
    out.results.push_back(*r);
    if (i > 0) {
      out.path_length_m +=
          (samples[i].T_world_cam.translation() - samples[i - 1].T_world_cam.translation()).norm();
    }
  }
  // Ground truth re-based on the first frame (types.h: world = first camera).
  const Eigen::Isometry3d T0_inv = samples.front().T_world_cam.inverse();
  const Eigen::Isometry3d gt = T0_inv * samples.back().T_world_cam;
  const Eigen::Isometry3d est = out.results.back().T_world_curr;
  out.final_translation_error_m = (gt.translation() - est.translation()).norm();
  out.final_rotation_error_deg = RotationDeg(gt.linear().transpose() * est.linear());
  return out;
}

/// Median of the covariance trace over successful, valid, non-faulty frames.
inline double MedianGoodTrace(const RunResult& run, const std::vector<Sample>& samples) {
  std::vector<double> v;
  for (std::size_t i = 1; i < run.results.size(); ++i) {
    const auto& r = run.results[i];
    if (!samples[i].faulty && r.success && r.covariance_valid) v.push_back(CovTrace(r));
  }
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Prints one line per frame (kept in the test log; docs/robustness.md quotes it).
inline void Log(const std::string& label, const RunResult& run) {
  std::string s;
  for (const auto& r : run.results) {
    s += r.success ? "+" : "-";
  }
  std::printf("[%s] frames %s  final err %.3f m / %.2f deg over %.2f m\n", label.c_str(), s.c_str(),
              run.final_translation_error_m, run.final_rotation_error_deg, run.path_length_m);
  for (const auto& r : run.results) {
    if (!r.success) {
      std::printf("[%s]   frame %lld: %s (fallback %s)\n", label.c_str(),
                  static_cast<long long>(r.frame_index), r.failure_reason.c_str(), r.fallback.c_str());
      std::string counts;
      for (const StageSummary& st : r.stages) {
        counts += " " + st.name + " " + std::to_string(st.input_count) + "->" +
                  std::to_string(st.output_count);
      }
      std::printf("[%s]     stages:%s\n", label.c_str(), counts.c_str());
    }
  }
}

/// Index of the first successful frame at or after `from` (-1 if none).
inline int FirstSuccessFrom(const RunResult& run, int from) {
  for (int i = from; i < static_cast<int>(run.results.size()); ++i) {
    if (run.results[static_cast<std::size_t>(i)].success) return i;
  }
  return -1;
}

/// The fault contract: the faulty frames report failure or low confidence
/// (checked by the caller where the case allows success), the run keeps
/// going, success again within 3 frames after the last faulty frame, and the
/// final error stays within the bound.
inline void ExpectRecovers(const RunResult& run, int last_faulty, double max_err_m,
                           double max_err_deg, const std::string& label) {
  ASSERT_FALSE(run.results.empty()) << label;
  const int ok = FirstSuccessFrom(run, last_faulty + 1);
  EXPECT_GE(ok, 0) << label << ": never recovered";
  EXPECT_LE(ok, last_faulty + 3) << label << ": recovered only at frame " << ok;
  // ...and stays recovered.
  for (int i = ok + 1; ok >= 0 && i < static_cast<int>(run.results.size()); ++i) {
    EXPECT_TRUE(run.results[static_cast<std::size_t>(i)].success)
        << label << " frame " << i << ": " << run.results[static_cast<std::size_t>(i)].failure_reason;
  }
  EXPECT_LE(run.final_translation_error_m, max_err_m) << label;
  EXPECT_LE(run.final_rotation_error_deg, max_err_deg) << label;
}

// ---- faults applied to images -------------------------------------------------

inline void Fill(StereoFrame* f, int value) {
  f->left.setTo(value);
  f->right.setTo(value);
}

/// Horizontal motion blur over `length` px (a box along the rows), both images.
inline void MotionBlur(StereoFrame* f, int length) {
  cv::Mat k = cv::Mat::ones(1, length, CV_32F) / static_cast<float>(length);
  cv::Mat l, r;
  cv::filter2D(f->left, l, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  cv::filter2D(f->right, r, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  f->left = l;
  f->right = r;
}

/// I' = gain * I + offset, saturating (a sudden exposure change).
inline void Exposure(StereoFrame* f, double gain, double offset) {
  cv::Mat l, r;
  f->left.convertTo(l, CV_8U, gain, offset);
  f->right.convertTo(r, CV_8U, gain, offset);
  f->left = l;
  f->right = r;
}

/// Contrast reduced to `fraction` around mid-grey plus seeded noise: a
/// low-texture (not textureless) view.
inline void LowContrast(StereoFrame* f, double fraction, double noise_sigma, int seed) {
  for (cv::Mat* m : {&f->left, &f->right}) {
    cv::Mat d;
    m->convertTo(d, CV_32F, fraction, 128.0 * (1.0 - fraction));
    cv::Mat n(d.size(), CV_32F);
    cv::RNG rng(static_cast<std::uint64_t>(seed) + (m == &f->left ? 0 : 1));
    rng.fill(n, cv::RNG::NORMAL, 0.0, noise_sigma);
    d += n;
    d.convertTo(*m, CV_8U);
  }
}

inline StereoFrame Clone(const StereoFrame& f) {
  StereoFrame c = f;
  c.left = f.left.clone();
  c.right = f.right.clone();
  return c;
}

}  // namespace robustness
}  // namespace vo
