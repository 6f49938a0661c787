// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The back end (issue 13): a Refiner sees the poses of the last frames and
// the landmark tracks observed in them, and may refine those poses (e.g. a
// fixed-lag sliding-window bundle adjustment, refiner/window_ba.h). It runs
// after a frame's motion has been integrated; the pipeline then continues
// from the refined newest pose.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vo/camera.h"
#include "vo/stage.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {

/// One stereo observation of a landmark in one frame (pixels, types.h).
struct LandmarkObservation {
  /// The track store's landmark id: the same physical point in every frame of
  /// the window that carries it. A track that an outlier rejector broke
  /// continues under a new id (a mismatch never joins two landmarks).
  std::int64_t landmark_id = -1;
  std::int64_t track_id = -1;  ///< the front end's Feature2D::track_id
  Eigen::Vector2d left_uv = Eigen::Vector2d::Zero();   ///< px
  Eigen::Vector2d right_uv = Eigen::Vector2d::Zero();  ///< px
  Eigen::Matrix2d left_covariance = Eigen::Matrix2d::Identity() * 0.25;   ///< Sigma, px^2
  Eigen::Matrix2d right_covariance = Eigen::Matrix2d::Identity() * 0.25;  ///< Sigma, px^2
};

/// One frame of the window.
struct WindowFrame {
  std::int64_t frame_sequence = -1;  ///< the pipeline's count (MotionProblem::frame_sequence)
  std::int64_t frame_index = 0;      ///< StereoFrame::index
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  std::vector<LandmarkObservation> observations;  ///< at most one per landmark
};

struct RefinerInput {
  /// The window, oldest first; the last entry is the frame just processed.
  /// Consecutive frames were linked by a successful motion. Not null.
  const std::vector<WindowFrame>* frames = nullptr;
  /// The reference head's camera (rectified pinhole pair). Not null.
  const StereoCamera* camera = nullptr;
};

struct RefinerOutput {
  /// True: T_world_cam holds refined poses; false: nothing changed
  /// (failure_reason says why, e.g. too few landmarks; not an error).
  bool refined = false;
  std::string failure_reason;
  /// One pose per input frame, same order; the oldest is the input's (the
  /// gauge). Refine() fills it with the input poses before calling the
  /// implementation, which replaces them when it refines.
  std::vector<Eigen::Isometry3d> T_world_cam;
  /// Marginal covariance of the newest refined pose, types.h right
  /// perturbation [dtheta; dt] of T_world_cam in the newest camera frame,
  /// relative to the oldest window pose (the gauge: it has zero uncertainty).
  Matrix6d covariance = Matrix6d::Zero();
  bool covariance_valid = false;
  int iterations = 0;
  int landmarks = 0;      ///< landmarks used (seen in >= 2 frames)
  int observations = 0;   ///< observations used
  double initial_cost = 0.0, final_cost = 0.0;  ///< robust cost, implementation defined
};

/// The back end. Refine() checks its input (non-null, at least one frame,
/// finite poses, observations with landmark ids, at most one observation
/// per landmark and frame) and then calls the implementation; bad input is a
/// non-OK Status, a window it cannot refine is data (refined = false).
class Refiner : public Stage {
 public:
  static constexpr const char* kStageKind = "refiner";

  Status Refine(const RefinerInput& input, RefinerOutput* out);
  /// How many frames (the newest included) this refiner wants in its window;
  /// 0 = it refines nothing, and the pipeline keeps no track store for it.
  /// A declared capability, fixed when the refiner is created.
  virtual int window_frames() const = 0;

 private:
  virtual Status DoRefine(const RefinerInput& input, RefinerOutput* out) = 0;
};

}  // namespace vo
