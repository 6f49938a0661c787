// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/io/platform_prior.h"

#include <cmath>
#include <utility>

#include "vo/config.h"
#include "vo/geometry/so3.h"
#include "vo/io/trajectory.h"

namespace vo {

Status PlatformPriorOptions::Validate() const {
  VO_VALIDATE(translation_sigma_fraction >= 0 && translation_sigma_fraction <= 10,
              "translation_sigma_fraction", translation_sigma_fraction);
  VO_VALIDATE(translation_sigma_floor_m > 0 && translation_sigma_floor_m <= 100,
              "translation_sigma_floor_m", translation_sigma_floor_m);
  VO_VALIDATE(rotation_sigma_deg > 0 && rotation_sigma_deg <= 180, "rotation_sigma_deg",
              rotation_sigma_deg);
  return OkStatus();
}

StatusOr<PlatformPrior> PlatformPrior::Create(std::vector<Eigen::Isometry3d> T_start_platform,
                                              const Eigen::Isometry3d& T_platform_camera,
                                              const PlatformPriorOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate().WithContext("PlatformPriorOptions"));
  if (T_start_platform.empty()) return InvalidArgumentError("platform prior: no pose");
  for (std::size_t i = 0; i < T_start_platform.size(); ++i) {
    if (!T_start_platform[i].matrix().allFinite()) {
      return InvalidArgumentError("platform prior: pose of frame " + std::to_string(i) +
                                  " is not finite");
    }
  }
  if (!T_platform_camera.matrix().allFinite()) {
    return InvalidArgumentError("platform prior: T_platform_camera is not finite");
  }
  PlatformPrior p;
  p.T_start_platform_ = std::move(T_start_platform);
  p.X_ = T_platform_camera;
  p.options_ = options;
  return p;
}

StatusOr<PlatformPrior> PlatformPrior::Open(const std::string& path, const std::string& frame_path,
                                            const PlatformPriorOptions& options) {
  VO_ASSIGN_OR_RETURN(std::vector<Eigen::Isometry3d> poses, ReadKittiPoses(path));
  if (poses.empty()) return InvalidArgumentError(path + ": no pose in the prior file");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (!frame_path.empty()) {
    VO_ASSIGN_OR_RETURN(X, ReadPoseLine(frame_path));
  }
  auto prior = Create(std::move(poses), X, options);
  if (!prior.ok()) return Status(prior.status().code(), path + ": " + prior.status().message());
  return prior;
}

StatusOr<MotionPrior> PlatformPrior::CameraMotion(int a, int b) const {
  for (int i : {a, b}) {
    if (i < 0 || i >= size()) {
      return OutOfRangeError("platform prior: frame " + std::to_string(i) + " is beyond its " +
                             std::to_string(size()) + " poses");
    }
  }
  const Eigen::Isometry3d M =
      T_start_platform_[static_cast<std::size_t>(a)].inverse() * T_start_platform_[static_cast<std::size_t>(b)];
  const double st = options_.translation_sigma_fraction * M.translation().norm() +
                    options_.translation_sigma_floor_m;
  const double sr = options_.rotation_sigma_deg * M_PI / 180.0 * std::sqrt(std::abs(b - a));
  Matrix6d S = Matrix6d::Zero();
  S.diagonal() << sr * sr, sr * sr, sr * sr, st * st, st * st, st * st;
  const Matrix6d A = Adjoint(X_.inverse());
  MotionPrior prior;
  prior.valid = true;
  prior.T_prev_curr = X_.inverse() * M * X_;
  prior.covariance = A * S * A.transpose();
  return prior;
}

Eigen::Isometry3d PlatformPrior::CameraPose(int origin, int i) const {
  return X_.inverse() * T_start_platform_[static_cast<std::size_t>(origin)].inverse() *
         T_start_platform_[static_cast<std::size_t>(i)] * X_;
}

StatusOr<Eigen::Isometry3d> ReadPoseLine(const std::string& path) {
  VO_ASSIGN_OR_RETURN(std::vector<Eigen::Isometry3d> poses, ReadKittiPoses(path));
  if (poses.size() != 1) {
    return InvalidArgumentError(path + ": " + std::to_string(poses.size()) +
                                " pose lines, expected exactly one (12 numbers: T_platform_camera)");
  }
  return poses.front();
}

}  // namespace vo
