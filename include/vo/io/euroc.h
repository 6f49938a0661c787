// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// EuRoC / ASL dataset reader (mav0/cam0, mav0/cam1, mav0/imu0, optional
// gt/cam0_T_W_C0_tum.txt next to mav0). The raw images are undistorted and
// rectified with vo::StereoRectifier; Read() returns rectified StereoFrames in
// the rectified left camera frame (types.h conventions).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vo/camera.h"
#include "vo/config.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {

struct EurocOptions {
  /// What to do with a data.csv row whose image file does not exist: "skip"
  /// (drop the row, record a warning) or "stop" (end the sequence before the
  /// first such row, record a warning).
  std::string missing_images = "skip";
  /// Max |t_left - t_right| for a stereo pair, seconds, > 0.
  double max_pair_offset_s = 0.002;
  /// Attach a gyro rotation prior (from imu0) to every frame but the first.
  bool imu_prior = true;
  /// Gyro bias subtracted before integration, rad/s, 3 values (IMU frame).
  std::vector<double> gyro_bias = {0.0, 0.0, 0.0};
  /// Standard deviation of the (unmodelled) bias, rad/s, > 0: the prior's
  /// rotation variance is noise_density^2 * dt + (bias_sigma * dt)^2 per axis.
  double gyro_bias_sigma = 0.005;
  template <class V>
  void ForEachField(V& v) {
    v("missing_images", missing_images);
    v("max_pair_offset_s", max_pair_offset_s);
    v("imu_prior", imu_prior);
    v("gyro_bias", gyro_bias);
    v("gyro_bias_sigma", gyro_bias_sigma);
  }
  Status Validate() const {
    VO_VALIDATE(missing_images == "skip" || missing_images == "stop", "missing_images",
                missing_images);
    VO_VALIDATE(max_pair_offset_s > 0, "max_pair_offset_s", max_pair_offset_s);
    VO_VALIDATE(gyro_bias.size() == 3, "gyro_bias", gyro_bias.size());
    VO_VALIDATE(gyro_bias_sigma > 0, "gyro_bias_sigma", gyro_bias_sigma);
    return OkStatus();
  }
};

/// One camera's sensor.yaml.
struct EurocCameraSensor {
  PinholeCamera camera;  ///< intrinsics, distortion (k1 k2 p1 p2), resolution
  Eigen::Isometry3d T_body_cam = Eigen::Isometry3d::Identity();  ///< T_BS
};
/// Parses a camera sensor.yaml line by line (not FileStorage). Errors name
/// "file:line".
StatusOr<EurocCameraSensor> ReadEurocCameraYaml(const std::string& path);

/// One IMU sample (imu0/data.csv).
struct ImuSample {
  std::int64_t t_ns = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< rad/s, IMU frame
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< m/s^2
};

class EurocSequence {
 public:
  /// `dir` is the mav0 folder or the folder that contains it.
  static StatusOr<EurocSequence> Open(const std::string& dir, const EurocOptions& options = {});

  int size() const { return static_cast<int>(left_files_.size()); }
  /// Rectified pair i; index = i, timestamp in seconds (ns * 1e-9); prior =
  /// GyroPrior(i-1, i) when enabled and the IMU covers the interval.
  StatusOr<StereoFrame> Read(int i) const;

  /// The rectified camera (what stages consume).
  const StereoCamera& camera() const { return rectifier_.camera(); }
  const CalibratedStereo& calibration() const { return calibration_; }
  const StereoRectifier& rectifier() const { return rectifier_; }
  std::int64_t timestamp_ns(int i) const { return stamps_ns_.at(i); }
  /// Rows skipped or other anomalies, each "cam1/data.csv:97: ... skipped".
  const std::vector<std::string>& warnings() const { return warnings_; }

  bool has_imu() const { return !imu_.empty(); }
  const std::vector<ImuSample>& imu() const { return imu_; }
  /// Gyro-integrated rotation between two times, expressed as T_prev_curr of
  /// the rectified left camera: R = R_rect_raw R_cam_imu R_imu0_imu1
  /// R_cam_imu^T R_rect_raw^T; rotation_only = true, translation variance 1e6.
  StatusOr<MotionPrior> GyroPrior(std::int64_t t0_ns, std::int64_t t1_ns) const;
  /// Mean gyro reading over [t0, t1] (a bias estimate for a static interval).
  StatusOr<Eigen::Vector3d> MeanGyro(std::int64_t t0_ns, std::int64_t t1_ns) const;

  bool has_ground_truth() const { return !ground_truth_.empty(); }
  /// T_world_cam (rectified left camera) per frame, re-based so that
  /// ground_truth()[0] = identity; frames without a GT stamp within 1 ms make
  /// the ground truth absent (and add a warning).
  const std::vector<Eigen::Isometry3d>& ground_truth() const { return ground_truth_; }

 private:
  std::string mav0_;
  EurocOptions options_;
  CalibratedStereo calibration_;
  StereoRectifier rectifier_;
  Eigen::Matrix3d R_rect_imu_ = Eigen::Matrix3d::Identity();
  double gyro_noise_density_ = 1.6968e-04;
  std::vector<std::string> left_files_, right_files_;
  std::vector<std::int64_t> stamps_ns_;
  std::vector<std::string> warnings_;
  std::vector<ImuSample> imu_;
  std::vector<Eigen::Isometry3d> ground_truth_;
};

}  // namespace vo
