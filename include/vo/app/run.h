// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Run one stereo sequence through a pipeline preset and write the standard
// output files: what the `vo_run` program does, as a library call, so that
// the program, the Python module (`vo.run`) and the batch runner
// (`python3 -m vo.batch`) write the same files.
//
// Output folder (created; nothing is written when `out` is empty):
//   config.yaml            the effective pipeline configuration
//   trajectory_kitti.txt   T_world_cam per frame (KITTI, one line per frame),
//                          written as the run goes: the pose known when the
//                          frame was processed (a crash loses nothing)
//   trajectory_refined_kitti.txt  the same frames with their FINAL poses: a
//                          back end (refiner) refines poses already written;
//                          written at the end of the run, also when it stops
//                          early or is interrupted (RunCallbacks::stop_requested).
//                          Without a refiner it equals trajectory_kitti.txt.
//   trajectory_tum.txt     the same with timestamps (TUM)
//   stats.csv              one row per frame (vo::FrameStatsWriter)
//   covariance.txt         per frame: index + the 36 values of T_prev_curr's 6x6
//   covariance_world.txt   covariance, and of T_world_curr's (vo/io/covariance.h)
//   prior_kitti.txt        with a platform prior: its camera trajectory
//   with ground truth (>= 2 frames): ground_truth_kitti.txt, eval.json,
//   trajectory.png, errors.png
//
// Unusable frames: a frame whose images cannot be read (missing, empty,
// truncated, 16-bit, wrong size) or that the pipeline refuses is reported as
// a failed frame (stats.csv: success 0, failure_reason "unusable frame: …"),
// its trajectory line repeats the last pose, and the run goes on: the next
// usable frame's motion spans the gap. With stop_on_bad_frame the run ends
// there instead (every pose before it is kept).
//
// Thread-safety: RunSequence() uses only its own objects; two calls may run
// at once on different output folders.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vo/camera.h"
#include "vo/eval/metrics.h"
#include "vo/io/platform_prior.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {

/// What to run. Exactly one of kitti, euroc, simulate (all empty: simulate
/// "drive").
struct RunOptions {
  std::string config;    ///< pipeline preset (YAML file), required
  std::string kitti;     ///< KITTI odometry folder (image_0/, image_1/, calib.txt)
  std::string euroc;     ///< EuRoC/ASL folder (mav0/ or its parent)
  std::string simulate;  ///< synthetic scenario name (vo::sim::ScenarioNames())
  /// With kitti: JPL camera models of the raw left and right images (any of
  /// .cahv/.cahvor/.cahvore), replacing calib.txt (docs/cahv.md); both or none.
  std::string cahv_left, cahv_right;
  std::string out;       ///< output folder; empty = write no file
  int first = 0;         ///< first frame, >= 0
  int last = -1;         ///< last frame (inclusive), -1 = the last; else >= first
  int step = 1;          ///< every step-th frame, >= 1
  int frames = -1;       ///< synthetic frames, -1 = the scenario's default; else >= 2
  int seed = 1;          ///< synthetic world seed, >= 0
  /// Nuisances, seeded by `seed`: rendered into a simulated world; on KITTI
  /// or EuRoC applied to the real images as they are read (sim::DegradeStereo).
  double noise = 0.0;        ///< pixel noise sigma, grey levels, [0, 100]
  double blur = 0.0;         ///< blur sigma, px, [0, 50]
  double gain_jitter = 0.0;  ///< per-frame gain change, [0, 1)
  /// simulate: sim::RenderOptions::supersample, 1 (one ray per pixel, the
  /// default) or 2 (2x2 rays area-averaged: the pixel-area integration of a
  /// real sensor, less aliasing; docs/results.md "Session 13").
  int supersample = 1;
  bool imu_prior = false;    ///< EuRoC: gyro rotation prior per frame
  /// With imu_prior: the mean gyro rate of the first S seconds is the bias,
  /// 0 = none, else (0, 3600).
  double gyro_bias_seconds = 0.0;
  /// Evaluation segment lengths, metres (each > 0); empty = automatic.
  std::vector<double> lengths;
  /// End the run at the first unusable frame instead of skipping it.
  bool stop_on_bad_frame = false;
  /// PipelineBuilder::SetThreads: tasks at once inside a frame, [1, 64]; the
  /// output is the same for any value. 0: the config's `pipeline: threads:`.
  int threads = 0;
  /// Issue 15, the platform's dead-reckoned prior (vo/io/platform_prior.h):
  /// a KITTI pose file with the platform's pose for every frame of the data
  /// set (frame 0 first, before --first/--step select); with simulate,
  /// "scenario" takes the scenario's own (rover_slip). Empty: no prior.
  std::string prior;
  /// T_platform_camera, one KITTI line; empty: identity (with "scenario":
  /// the scenario's).
  std::string prior_frame;
  PlatformPriorOptions prior_sigma;  ///< the prior's stated 1-sigma

  /// Field-named messages ("RunOptions::step = 0. Violated constraint: …").
  Status Validate() const;
};

/// A uniform view of the three kinds of input (KITTI, EuRoC, synthetic),
/// with the frame range already applied: frame i of 0..size-1.
struct SequenceSource {
  int size = 0;
  StereoCamera camera;
  std::vector<Eigen::Isometry3d> ground_truth;  ///< T_world_cam per frame; empty when unknown
  std::vector<double> timestamps;               ///< seconds per frame
  std::function<StatusOr<StereoFrame>(int)> read;  ///< frame i; errors name the file
  std::vector<std::string> warnings;            ///< from opening (skipped rows, bias)
  /// Frame i's number in the data set (before --first/--step).
  std::vector<int> frame_numbers;
  /// With a platform prior: its dead-reckoned camera pose per frame in the
  /// first frame's camera frame (what VO would say if it believed the prior).
  std::vector<Eigen::Isometry3d> prior_T_world_cam;
};

/// RunOptions::prior value naming the scenario's own prior.
inline constexpr const char* kScenarioPrior = "scenario";

/// Opens the sequence `options` names (calibration, file lists, ground
/// truth; images are read by `read`).
StatusOr<SequenceSource> OpenSequence(const RunOptions& options);

/// After each frame (for a progress line).
struct RunProgress {
  int frame = 0;    ///< frames done, 1..frames
  int frames = 0;   ///< frames in the run
  int inliers = 0;  ///< of the frame just done
  int failed = 0;   ///< failed frames so far (unusable ones included)
  double elapsed_s = 0.0;
};

/// Optional observers; the library itself never prints.
struct RunCallbacks {
  std::function<void(const RunProgress&)> progress;
  /// Warnings as they arise (also collected in RunSummary::warnings).
  std::function<void(const std::string&)> warning;
  /// Asked before each frame; true ends the run there like a stop
  /// (RunSummary::stopped, stop_reason "interrupted"), the output files
  /// (trajectory_refined_kitti.txt included) and the evaluation still written.
  /// vo_run sets it from SIGINT/SIGTERM.
  std::function<bool()> stop_requested;
};

struct RunSummary {
  int frames = 0;        ///< trajectory lines written (frames run)
  int failed = 0;        ///< frames without a motion estimate, unusable ones included
  int unusable = 0;      ///< frames skipped because they could not be read or processed
  double mean_ms = 0.0;  ///< pipeline ms per processed frame, the first one excluded
  double mean_inliers = 0.0;  ///< the same frames
  /// The run ended before the last frame (stop_on_bad_frame, a write error,
  /// or no usable frame at all); stop_reason says why ("frame 12: …").
  bool stopped = false;
  std::string stop_reason;
  std::vector<std::string> warnings;
  std::vector<Eigen::Isometry3d> T_world_cam;  ///< per frame, as written when processed
  /// Per frame, the final poses (the back end's last refinement of each);
  /// equal to T_world_cam without a refiner. The evaluation uses these.
  std::vector<Eigen::Isometry3d> T_world_cam_refined;
  /// With ground truth: the evaluation, eval.json's text (with the motion
  /// NEES) and the human-readable summary.
  bool evaluated = false;
  eval::Evaluation evaluation;
  std::string eval_json;
  std::string eval_text;
};

/// Prefix of stats.csv's failure_reason for an unusable frame.
inline constexpr const char* kUnusableFramePrefix = "unusable frame: ";

/// Runs the sequence. Errors (bad options, config, data, an output folder
/// that cannot be created) come before any frame is processed; once frames
/// run, problems end up in the summary (stopped, warnings).
StatusOr<RunSummary> RunSequence(const RunOptions& options, const RunCallbacks& callbacks = {});

}  // namespace vo
