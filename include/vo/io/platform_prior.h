// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The platform's dead-reckoned prior (issue 15; Doc 6.5 p.5, TransferCameras:
// the JPL flow takes the rover's "log record", wheel odometry + IMU, as the
// prior of each step and VO corrects it).
//
// Input: the platform's pose per frame in its own start frame, KITTI pose
// format (12 numbers per line, one line per frame of the data set, frame 0
// first), and the camera in the platform frame, T_platform_camera (one KITTI
// line; identity when not given). The prior of a step is the platform's
// change between the two frames moved into the camera frame,
//   T_cam_a_cam_b = X^-1 (P_a^-1 P_b) X,   X = T_platform_camera,
// with a stated 1-sigma: translation sigma_t = fraction * |distance| + floor
// (isotropic; wheel slip scales with the distance driven), rotation sigma_r
// per frame (isotropic, times sqrt of the frames spanned), both in the
// platform frame and mapped with the adjoint: Sigma_cam = Ad(X^-1) Sigma Ad(X^-1)^T
// (types.h's right perturbation: X^-1 M Exp(d) X = C Exp(Ad(X^-1) d)).
//
// A prior is evidence, not truth: the pipeline uses it to place its search
// windows and boxes and as the fallback of a failed frame, never as a
// measurement in the fit (docs/robustness.md, "Platform prior").
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "vo/status.h"
#include "vo/types.h"

namespace vo {

struct PlatformPriorOptions {
  /// Translation 1-sigma per frame as a fraction of the prior's distance
  /// (covers slip up to about this fraction), [0, 10].
  double translation_sigma_fraction = 0.3;
  /// Translation 1-sigma floor, m, (0, 100]: a standing platform is not
  /// known to the millimetre.
  double translation_sigma_floor_m = 0.01;
  /// Rotation 1-sigma per frame, degrees, (0, 180].
  double rotation_sigma_deg = 0.2;
  Status Validate() const;
};

class PlatformPrior {
 public:
  /// `T_start_platform[i]`: the platform's pose at frame i of the data set.
  /// Errors: empty, non-finite pose, bad options.
  static StatusOr<PlatformPrior> Create(std::vector<Eigen::Isometry3d> T_start_platform,
                                        const Eigen::Isometry3d& T_platform_camera,
                                        const PlatformPriorOptions& options = {});
  /// Reads `path` (KITTI poses) and, unless `frame_path` is empty,
  /// T_platform_camera from `frame_path` (one KITTI line). Errors name
  /// "file:line".
  static StatusOr<PlatformPrior> Open(const std::string& path, const std::string& frame_path,
                                      const PlatformPriorOptions& options = {});

  /// Frames the prior covers (0..size-1).
  int size() const { return static_cast<int>(T_start_platform_.size()); }
  const Eigen::Isometry3d& T_platform_camera() const { return X_; }
  /// The camera's motion prior from data-set frame a to frame b (both in
  /// [0, size)); OutOfRange naming the frame otherwise.
  StatusOr<MotionPrior> CameraMotion(int a, int b) const;
  /// The camera's dead-reckoned pose at frame i in the camera frame of frame
  /// `origin`: X^-1 P_origin^-1 P_i X (both in [0, size): not checked).
  Eigen::Isometry3d CameraPose(int origin, int i) const;

 private:
  PlatformPrior() = default;
  std::vector<Eigen::Isometry3d> T_start_platform_;
  Eigen::Isometry3d X_ = Eigen::Isometry3d::Identity();
  PlatformPriorOptions options_;
};

/// Reads a file holding exactly one KITTI pose line (12 numbers; blank and
/// '#' lines ignored). Errors name "file:line".
StatusOr<Eigen::Isometry3d> ReadPoseLine(const std::string& path);

}  // namespace vo
