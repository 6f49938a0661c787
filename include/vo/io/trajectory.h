// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Trajectory files, readable by `evo` (evo_traj kitti|tum):
// * KITTI: one line per pose, the 3x4 row-major [R|t] of T_world_cam, %.12g.
// * TUM:   "t tx ty tz qx qy qz qw" (seconds, metres, unit quaternion), %.12g.
// Lines starting with '#' and blank lines are skipped when reading.
// Plus a per-frame statistics CSV of vo::MotionResult.
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vo/status.h"
#include "vo/types.h"

namespace vo {

enum class TrajectoryFormat { kKitti, kTum };

/// "kitti" or "tum" → format; anything else is InvalidArgument.
StatusOr<TrajectoryFormat> ParseTrajectoryFormat(const std::string& name);

struct Trajectory {
  /// Seconds; for KITTI files (no time column) the line index (0, 1, 2, …).
  std::vector<double> timestamps;
  std::vector<Eigen::Isometry3d> poses;  ///< T_world_cam
};

/// Reads a trajectory. Errors name "file:line" (wrong number count, non-finite
/// value, a rotation that is not orthonormal within 1e-3, a zero quaternion).
/// KITTI rotations are re-orthonormalised (files carry ~7 digits).
StatusOr<Trajectory> ReadTrajectory(const std::string& path, TrajectoryFormat format);
/// Convenience: the poses of a KITTI file.
StatusOr<std::vector<Eigen::Isometry3d>> ReadKittiPoses(const std::string& path);

/// Writes the whole trajectory (timestamps ignored for KITTI; for TUM they must
/// have the size of poses, or be empty = 0.1 s per index).
Status WriteTrajectory(const std::string& path, const Trajectory& trajectory,
                       TrajectoryFormat format);
Status WriteKittiPoses(const std::string& path, const std::vector<Eigen::Isometry3d>& poses);

/// One formatted line (no newline) for a pose.
std::string FormatKittiPose(const Eigen::Isometry3d& T_world_cam);
std::string FormatTumPose(double timestamp, const Eigen::Isometry3d& T_world_cam);

/// Appends one pose per call and flushes, so an interrupted run keeps every
/// pose written so far.
class TrajectoryWriter {
 public:
  static StatusOr<std::unique_ptr<TrajectoryWriter>> Open(const std::string& path,
                                                          TrajectoryFormat format);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  /// timestamp is ignored for KITTI.
  Status Append(double timestamp, const Eigen::Isometry3d& T_world_cam);
  Status Close();
  int count() const { return count_; }

 private:
  TrajectoryWriter(std::FILE* f, std::string path, TrajectoryFormat format)
      : file_(f), path_(std::move(path)), format_(format) {}
  std::FILE* file_ = nullptr;
  std::string path_;
  TrajectoryFormat format_;
  int count_ = 0;
};

/// Per-frame statistics CSV, one row per MotionResult, flushed per row.
/// Columns: frame,success,failure_reason,fallback,features,matches,inliers,
/// <stage>_ms,<stage>_in,<stage>_out for each stage name (summed ms; input
/// count of the first call, output count of the last call of that stage in the
/// frame),other_ms,total_ms,cov_rx,cov_ry,cov_rz,cov_tx,cov_ty,
/// cov_tz (the covariance diagonal: rad^2 then m^2; empty when not valid),
/// prior_m,slip (issue 15, with a platform prior: the prior's camera distance
/// for the frame, m, and 1 - VO's distance / the prior's for a successful
/// frame whose prior moves >= 1 mm; empty otherwise). The stage columns are `stage_names` if given, else the stages of the first
/// result; a stage that appears later and is not a column is added to
/// `other_ms`.
class FrameStatsWriter {
 public:
  static StatusOr<std::unique_ptr<FrameStatsWriter>> Open(
      const std::string& path, const std::vector<std::string>& stage_names = {});
  ~FrameStatsWriter();
  FrameStatsWriter(const FrameStatsWriter&) = delete;
  FrameStatsWriter& operator=(const FrameStatsWriter&) = delete;

  /// `prior` (may be null): the frame's platform prior, for prior_m and slip.
  Status Append(const MotionResult& result, const MotionPrior* prior = nullptr);
  Status Close();

 private:
  FrameStatsWriter(std::FILE* f, std::string path, std::vector<std::string> stages)
      : file_(f), path_(std::move(path)), stages_(std::move(stages)) {}
  Status WriteHeader();
  std::FILE* file_ = nullptr;
  std::string path_;
  std::vector<std::string> stages_;
  bool header_written_ = false;
};

}  // namespace vo
