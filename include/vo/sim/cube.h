// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Johansson's point-level experiment 6 (4.8.1): a 3x3x3 cube of points 25 cm
// apart around (0, 0, -2) in his coordinates (z backwards), i.e. (0, 0, +2) in
// ours (in front of the camera), projected through a rectified stereo camera,
// optionally with uniform pixel noise in [-a, a] on every image coordinate.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "vo/camera.h"
#include "vo/config.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {
namespace sim {

struct CubeOptions {
  double noise_px = 0.0;    ///< half-width a of the uniform noise, px, >= 0 (Johansson: 0.5)
  std::uint64_t seed = 1;   ///< noise seed
  double spacing_m = 0.25;  ///< distance between neighbours, > 0
  double distance_m = 2.0;  ///< cube centre on the optical axis, > 1.5 * spacing_m
  /// Pixel sigma used for the covariances; <= 0 → a / sqrt(3) (the uniform
  /// distribution's sigma), or 0.05 px when noise_px = 0.
  double covariance_sigma_px = -1.0;
  template <class V>
  void ForEachField(V& v) {
    v("noise_px", noise_px);
    v("spacing_m", spacing_m);
    v("distance_m", distance_m);
    v("covariance_sigma_px", covariance_sigma_px);
  }
  Status Validate() const {
    VO_VALIDATE(noise_px >= 0, "noise_px", noise_px);
    VO_VALIDATE(spacing_m > 0, "spacing_m", spacing_m);
    VO_VALIDATE(distance_m > 1.5 * spacing_m, "distance_m", distance_m);
    return OkStatus();
  }
};

/// Two observations of the same 27 points: prev[k] and curr[k] are point k
/// (track_id = k), T_prev_curr the true motion.
struct CubeFramePair {
  Eigen::Isometry3d T_prev_curr = Eigen::Isometry3d::Identity();
  std::vector<StereoFeature> prev;
  std::vector<StereoFeature> curr;
};

struct CubeExperiment {
  StereoCamera camera;
  std::vector<Eigen::Isometry3d> T_world_cam;  ///< ground truth per frame
  /// Johansson's construction: for the motion from frame k to k+1 the cube is
  /// placed in front of camera k (so all 27 points are always visible) and
  /// observed from both cameras. pairs.size() = T_world_cam.size() - 1.
  std::vector<CubeFramePair> pairs;
  /// A cube fixed in the world (centre at (0, 0, distance) of frame 0) seen
  /// from every pose; points behind the camera (Z < 0.1 m) or outside either
  /// image are omitted (during the 90 deg turn the cube leaves the view).
  std::vector<std::vector<StereoFeature>> frames;
};

/// A stereo observation of p_cam with noise already added to the pixels,
/// triangulated with StereoCamera::Triangulate and a covariance propagated to
/// first order from independent pixel variances sigma_px^2 (uL, vL, uR, vR).
StereoFeature MakeStereoFeature(const StereoCamera& camera, const Eigen::Vector2d& left,
                                const Eigen::Vector2d& right, double sigma_px);

/// Builds the experiment for `trajectory` (default: Johansson6Trajectory()).
StatusOr<CubeExperiment> MakeCubeExperiment(const StereoCamera& camera,
                                            const CubeOptions& options = {},
                                            const std::vector<Eigen::Isometry3d>& trajectory = {});

}  // namespace sim
}  // namespace vo
