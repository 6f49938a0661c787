// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Core data types shared by every stage.
//
// CONVENTIONS (stated once, used everywhere)
// * Camera frame ("cam"): the LEFT rectified camera, x right, y down, z forward
//   (optical axis), metres. The same as OpenCV and KITTI.
// * Pixel coordinates: (u, v) = (column, row), origin at the CENTRE of the top
//   left pixel, so pixel (c, r) covers [c-0.5, c+0.5] x [r-0.5, r+0.5].
// * Poses: `T_a_b` is the rigid transform that maps a point expressed in frame b
//   into frame a: p_a = T_a_b * p_b. Composition chains inner names:
//   T_a_c = T_a_b * T_b_c. `T_prev_curr` maps current-frame points into the
//   previous frame, i.e. it is the pose of the current camera in the previous
//   camera frame. The trajectory is T_world_cam with world = camera frame of
//   frame 0, so T_world_curr = T_world_prev * T_prev_curr.
// * In Matthies' notation (Doc 6.5 p.25) the point motion is Q = R P + T with P
//   in the previous and Q in the current frame, i.e. (R, T) = T_curr_prev.
// * Motion covariance: 6x6 over the perturbation delta = [dtheta (rad); dt (m)]
//   with T_prev_curr_true = T_prev_curr_est * Exp(delta) (right perturbation,
//   expressed in the current camera frame); rotation block first.
// * Covariances are always Sigma (variance, units^2), never Sigma^-1.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace vo {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// A 2-D image feature.
struct Feature2D {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  ///< pixels (see conventions)
  /// Position covariance Sigma, px^2. Identity*0.25 until a matcher sets it.
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity() * 0.25;
  double score = 0.0;   ///< detector response; larger is better
  std::int64_t track_id = -1;  ///< stable id across frames (-1: unassigned)
  int age = 0;          ///< number of frames this feature has been tracked
};

/// Features detected in one image plus optional descriptors (one row each).
struct FeatureSet {
  std::vector<Feature2D> features;
  cv::Mat descriptors;  ///< empty, or features.size() rows (e.g. CV_8U x 32)
  /// Pyramid level the features were detected (and described) at; positions
  /// are level-0 pixels either way, but only on the grid of this level (e.g.
  /// fast_grid detect_level under blur). 0 for the thesis detectors.
  int level = 0;
  void clear() {
    features.clear();
    descriptors.release();
    level = 0;
  }
  std::size_t size() const { return features.size(); }
};

/// A feature seen in both rectified images and triangulated.
struct StereoFeature {
  Feature2D left;               ///< left image observation
  Feature2D right;              ///< right image observation
  Eigen::Vector3d p_cam = Eigen::Vector3d::Zero();  ///< 3-D point, metres
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  ///< Sigma, m^2
  int left_index = -1;   ///< row in the frame's left FeatureSet (-1: none)
  int right_index = -1;  ///< row in the frame's right FeatureSet (-1: none)
  std::int64_t track_id = -1;   ///< same as left.track_id
};

/// A correspondence between the previous and the current frame: indices into
/// FrameState::stereo of each frame.
struct TemporalMatch {
  int prev = -1;
  int curr = -1;
};

/// Optional external motion estimate for a frame (wheel odometry, IMU).
struct MotionPrior {
  bool valid = false;
  Eigen::Isometry3d T_prev_curr = Eigen::Isometry3d::Identity();
  Matrix6d covariance = Matrix6d::Identity();  ///< same convention as above
  bool rotation_only = false;  ///< true when only the rotation is known (gyro)
};

/// Where a motion hypothesis (the guess that places tracking windows and
/// boxes) comes from (Doc 6.5 p.5, p.20-21; issue 12 acquisition).
enum class PredictionSource {
  kPrior,             ///< the frame's external prior (wheel odometry, IMU)
  kConstantVelocity,  ///< the last successful motion
  kImageMotion,       ///< rotation from the global image shift at a coarse scale
  kZeroMotion,        ///< no motion (standing still, or nothing better known)
};
/// "prior", "constant_velocity", "image_motion", "zero_motion".
const char* PredictionSourceName(PredictionSource source);

/// One synchronised, rectified stereo pair: the pipeline's input.
struct StereoFrame {
  std::int64_t index = 0;      ///< frame number in the sequence
  double timestamp = 0.0;      ///< seconds
  cv::Mat left;                ///< CV_8UC1, rectified
  cv::Mat right;               ///< CV_8UC1, rectified, same size as left
  MotionPrior prior;           ///< optional
};

/// Timing and counts of one stage for one frame.
struct StageSummary {
  std::string stage;   ///< "detector", "stereo_matcher", …
  std::string name;    ///< implementation name, e.g. "forstner"
  double ms = 0.0;     ///< wall-clock milliseconds
  int input_count = 0;
  int output_count = 0;
  std::string message; ///< why it produced nothing, when it did
};

/// A pose the back end (Refiner) refined: frame `frame_index`
/// (StereoFrame::index) now has T_world_cam.
struct RefinedPose {
  std::int64_t frame_index = 0;
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
};

/// The result of one Pipeline::Process() call.
struct MotionResult {
  std::int64_t frame_index = 0;
  bool success = false;           ///< a motion was estimated from this frame
  std::string failure_reason;     ///< empty on success
  /// Motion since the previous frame. On failure: the fallback used (prior,
  /// constant velocity or identity, see `fallback`).
  Eigen::Isometry3d T_prev_curr = Eigen::Isometry3d::Identity();
  /// Of T_prev_curr. On failure: the assumed 1-sigma spread of the fallback
  /// motion (covariance_valid stays false: nothing was measured).
  Matrix6d covariance = Matrix6d::Identity();
  bool covariance_valid = false;  ///< false: covariance is "unknown" (or a fallback's spread)
  std::string fallback;           ///< "", "prior", "constant_velocity", "identity"
  Eigen::Isometry3d T_world_curr = Eigen::Isometry3d::Identity();
  /// Of T_world_curr (same convention): every frame's `covariance` composed
  /// along the chain (a failed frame's fallback spread included, NaN after a
  /// non-finite one) plus the run's common scale error
  /// (PipelineOptions::world_scale_sigma) and rotation rate
  /// (world_rotation_sigma; vo/geometry/world_covariance.h).
  /// Zero on a first frame. Not changed by a refiner.
  Matrix6d world_covariance = Matrix6d::Zero();
  int num_features = 0;    ///< stereo features in the current frame
  int num_matches = 0;     ///< temporal matches before outlier rejection
  int num_inliers = 0;     ///< matches used in the final fit
  /// The current features' track ids (StereoFeature::track_id) of those
  /// num_inliers matches, in the fit's order: the reference head's first,
  /// then each extra head's (ids are unique within a head). Empty on a
  /// failed or first frame.
  std::vector<std::int64_t> inlier_track_ids;
  /// Acquisition (issue 12): the motion hypothesis whose tracking won (most
  /// inliers after the pre-fit rejectors), how many were tried, and the
  /// winner's inlier count before the fit. Unset on a first frame.
  PredictionSource prediction = PredictionSource::kZeroMotion;
  int hypotheses_tried = 0;
  int prediction_inliers = 0;
  /// The fitted translation could not be told from none (PipelineOptions::
  /// stationary_gate): T_prev_curr has the fitted rotation and no translation.
  bool stationary = false;
  /// The largest per-axis pixel sigma added to this frame's current
  /// observations because the two frames' sharpness differed
  /// (PipelineOptions::blur_floor); 0: none added.
  double blur_floor_px = 0.0;
  double total_ms = 0.0;
  std::vector<StageSummary> stages;
  /// Back end (refiner.h): the window poses it refined on this frame, oldest
  /// first, the current frame last (then T_world_curr equals the last one).
  /// Earlier frames' poses were already reported; their final values are
  /// the last refinement seen for each (trajectory_refined_kitti.txt). Empty
  /// without a refiner or when it refined nothing.
  std::vector<RefinedPose> refined;
  /// Marginal covariance of the refined current pose relative to the oldest
  /// window pose (RefinerOutput::covariance); valid only when refined.
  Matrix6d refined_covariance = Matrix6d::Zero();
  bool refined_covariance_valid = false;
  /// The window's oldest pose, which the back end holds fixed and
  /// refined_covariance is relative to (vo_run's covariance_window.txt);
  /// set when refined.
  RefinedPose refined_reference;
};

}  // namespace vo
