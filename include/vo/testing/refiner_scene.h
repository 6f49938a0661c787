// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// A synthetic window for back ends (Refiner): known poses and landmarks,
// stereo observations with optional noise and disparity offset. Used by the
// Refiner conformance suite (conformance.h) and by refiner tests; header-only,
// no GoogleTest.
#pragma once

#include <algorithm>
#include <vector>

#include <opencv2/core.hpp>

#include "vo/camera.h"
#include "vo/geometry/so3.h"
#include "vo/refiner.h"

namespace vo {
namespace testing {

/// A synthetic back-end window: a camera driving forward (1 m per frame, a
/// slight turn), `landmarks` points 4..40 m ahead seen in every frame with
/// stereo observations of pixel sigma `noise_px` (exact when 0). The oldest
/// pose is the identity; `truth` gets the true poses.
struct RefinerScene {
  StereoCamera camera;
  RefinerScene() {
    camera.fx = camera.fy = 500;
    camera.cx = 320;
    camera.cy = 240;
    camera.baseline = 0.5;
    camera.width = 640;
    camera.height = 480;
  }
  std::vector<WindowFrame> Window(int frames, int landmarks, double noise_px, unsigned seed,
                                  std::vector<Eigen::Isometry3d>* truth,
                                  double disparity_offset_px = 0.0) const {
    cv::RNG rng(seed);
    truth->clear();
    for (int k = 0; k < frames; ++k) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = ExpSO3(Eigen::Vector3d(0.0, 0.02 * k, 0.0));
      T.translation() = Eigen::Vector3d(0.05 * k * k * 0.1, 0.0, 1.0 * k);
      truth->push_back(T);
    }
    std::vector<WindowFrame> window(static_cast<std::size_t>(frames));
    for (int k = 0; k < frames; ++k) {
      window[static_cast<std::size_t>(k)].frame_sequence = 100 + k;
      window[static_cast<std::size_t>(k)].frame_index = 100 + k;
      window[static_cast<std::size_t>(k)].T_world_cam = (*truth)[static_cast<std::size_t>(k)];
    }
    const Eigen::Isometry3d& T_last = truth->back();
    for (int j = 0; j < landmarks; ++j) {
      // In front of the last camera, inside every image of the window.
      const double z = rng.uniform(4.0, 40.0);
      const Eigen::Vector3d p_last(rng.uniform(-0.3, 0.3) * z, rng.uniform(-0.2, 0.2) * z, z);
      const Eigen::Vector3d X = T_last * p_last;
      for (int k = 0; k < frames; ++k) {
        const Eigen::Vector3d p = (*truth)[static_cast<std::size_t>(k)].inverse() * X;
        LandmarkObservation o;
        o.landmark_id = 1000 + j;
        o.track_id = 7000 + j;
        o.left_uv = camera.ProjectLeft(p);
        o.right_uv = camera.ProjectRight(p) + Eigen::Vector2d(disparity_offset_px, 0.0);
        const double s2 = std::max(noise_px * noise_px, 1e-4);
        o.left_covariance = o.right_covariance = Eigen::Matrix2d::Identity() * s2;
        if (noise_px > 0.0) {
          o.left_uv += Eigen::Vector2d(rng.gaussian(noise_px), rng.gaussian(noise_px));
          o.right_uv += Eigen::Vector2d(rng.gaussian(noise_px), rng.gaussian(noise_px));
        }
        window[static_cast<std::size_t>(k)].observations.push_back(o);
      }
    }
    return window;
  }
};

}  // namespace testing
}  // namespace vo
