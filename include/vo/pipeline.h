// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// PipelineBuilder and Pipeline: compose the stages and run them frame by frame.
//
// Per frame (Doc 6.5 p.1 and Johansson fig. 3.1 in one flow):
//  1. build image pyramids (levels = max over the stages' needs);
//  2. tracker in kTrackIntoLeft mode: track previous stereo features into the
//     current left image, stereo-match them (the JPL re-match);
//  3. detect new features in the left image (and right, if the matcher needs
//     right features), retained features passed so cells are skipped;
//     stereo-match them;
//  4. tracker in kMatchStereoFeatures mode: match previous to current;
//  5. outlier rejectors of phase kBeforeFit, in order;
//  6. motion solvers in order, each started from the previous one's answer;
//  7. rejectors of phase kAfterFit, each followed by a refit of the solver
//     chain, up to max_refits times;
//  8. accumulate T_world_curr; on failure use the fallback motion and report it;
//  9. the back end (Refiner, when its window_frames() > 0): the frame joins the
//     track store's window and the refiner may refine the window's poses;
//     the pipeline continues from the refined current pose.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vo/camera.h"
#include "vo/config.h"
#include "vo/detector.h"
#include "vo/motion_solver.h"
#include "vo/outlier_rejector.h"
#include "vo/refiner.h"
#include "vo/status.h"
#include "vo/stereo_matcher.h"
#include "vo/tracker.h"
#include "vo/types.h"

namespace vo {

struct PipelineOptions {
  /// Minimum inliers for a motion to be accepted, >= 3.
  int min_inliers = 8;
  /// Refits after kAfterFit rejection, 0..20.
  int max_refits = 3;
  /// Refit guard (not in the seeds): a refit whose motion covariance
  /// determinant grew by more than exp(refit_guard) over the fit before that
  /// rejection and whose motion left that fit's 95 % region is undone (the
  /// rejection removed the points that pinned the motion: a runaway of the
  /// reject/refit loop); the earlier fit and its inliers are kept and the
  /// stage summary says so. 0 disables (the seeds' loop). >= 0.
  double refit_guard = 0.0;
  /// Re-judging refits (issue 12, session 26; not in the seeds): each round
  /// of the kAfterFit rejectors judges every match the fit started from
  /// around the latest fit, instead of only the previous round's survivors,
  /// so a match removed around the frame's first (biased) fit can return;
  /// the loop ends when a round keeps the same matches as the round before,
  /// or after max_refits rounds. false: the seeds' shrinking loop (Doc 6.5
  /// p.30).
  bool refit_rejudge = false;
  /// Motion used when a frame fails: "constant_velocity" (the last good
  /// motion), "identity", or "prior" (the frame's prior when valid, else
  /// constant velocity).
  std::string fallback = "prior";
  /// Predict the tracking window with the frame's prior when valid, else with
  /// constant velocity ("constant_velocity") or identity ("identity").
  std::string prediction = "constant_velocity";
  /// Model refinement (Doc 6.5 p.30-31, step 7): keep a durable landmark per
  /// track and fuse each new observation into it; solvers see the fused point.
  bool model_refinement = false;
  /// Drop tracks older than this many frames (0: never), forcing refresh.
  int max_track_age = 0;
  /// Trackers that track into the left image (kTrackIntoLeft): add each
  /// tracked position's covariance to the current point of this motion (the
  /// right match follows the tracked pixel, so the point moves sideways by
  /// Z/f times the tracking error, which the stereo matcher's covariance
  /// does not contain). Not in the seeds. Measured (jpl.yaml, session 2):
  /// synthetic drive 200 frames t_err 0.061 -> 0.048 %, motion NEES 115 -> 34
  /// at 2 DN noise, but kitti-06 0.94 -> 1.01 % and the kitti-raw endpoint
  /// 0.57 -> 0.95 % away from best.yaml's; so off by default.
  bool add_tracking_covariance = false;
  /// Acquisition without a trusted prediction (issue 12): when the primary
  /// hypothesis (prior, else constant velocity) tracks fewer than
  /// acquire_ratio times the last good frame's pre-fit inliers, or the last
  /// frame failed, the alternates are tried too (the rotation of the global
  /// image motion, zero motion, the last motion with doubled spread) and the
  /// one with the most pre-fit inliers wins; a failed frame is re-detected
  /// from scratch; and a motion farther than hypothesis_gate (squared
  /// Mahalanobis distance, 6 dof) from every motion the platform can have
  /// made (prior or constant velocity, image-motion rotation) with fewer than
  /// weak_support_inliers inliers fails. false: the pre-issue-12 behaviour.
  bool acquisition = true;
  double acquire_ratio = 0.5;      ///< [0, 1]
  double hypothesis_gate = 16.81;  ///< chi^2_6 at 0.99, > 0
  int weak_support_inliers = 20;   ///< >= 0
  /// After the fit, when the median distance between where the tracked
  /// hypothesis and the fitted motion put the inlier points exceeds
  /// retrack_gap_px, track again around the fitted motion (tight spread)
  /// and keep it if the refit has at least as many inliers; at most
  /// max_retracks times (0 disables).
  double retrack_gap_px = 5.0;     ///< > 0
  int max_retracks = 2;            ///< [0, 5]
  /// Zero-translation decision (issue 12, stops; not in the seeds): after a
  /// successful fit, when the image residuals of the fitted rotation without
  /// translation exceed the fitted motion's by at most stationary_gate times
  /// their own noise variance (an F test on chi^2_3 scale, see
  /// pipeline/stationary_test.h), the frame reports that rotation with zero
  /// translation (MotionResult::stationary) and the fit's covariance plus
  /// the dropped translation's square. 0 disables (the seeds' behaviour).
  double stationary_gate = 0.0;    ///< >= 0
  /// The points of that test: "fit" (the final inliers, after the kAfterFit
  /// rejectors) or "before_fit" (the inliers the fit started from; session
  /// 11). The kAfterFit rejectors keep the points that agree with the fitted
  /// motion, so on "fit" a fitted translation is tested on points selected
  /// for agreeing with it: at a stop, best's post-fit rigidity test left
  /// 5-7 mm of translation looking significant (lambda > 80 against a gate of
  /// 40) while the car stood (docs/results.md "Session 11").
  std::string stationary_points = "fit";
  /// Pixel-covariance floor of a frame pair whose sharpness differs (issue
  /// 16, session 26; not in the seeds): per image axis, r = the ratio of the
  /// two left images' gain-normalised gradient energies (larger over
  /// smaller); where r >= 2 every current observation gets
  /// (blur_floor * (r - 1))^2 px^2 more variance on that axis, common to its
  /// left and right pixel (pipeline/blur_floor.h for the measurements).
  /// Clean and uniformly blurred sequences stay under r = 1.5: unchanged.
  /// MotionResult::blur_floor_px reports it. 0 disables. [0, 10].
  double blur_floor = 0.0;
  /// Model error of MotionResult::world_covariance (issue 16, not in the
  /// seeds): the standard deviation of one relative scale error shared by
  /// every translation of the run (calibrated baseline and focal length, a
  /// persistent disparity offset, a one-signed depth bias), propagated
  /// coherently along the chain (vo/geometry/world_covariance.h). 0: the
  /// motions' errors alone, taken independent. [0, 0.5).
  double world_scale_sigma = 0.0;
  /// Model error of MotionResult::world_covariance (issue 16, session 25; not
  /// in the seeds): the standard deviation, in rad per metre travelled on
  /// each axis, of one rotation rate shared by every motion of the run (a
  /// flow bias of one sign, e.g. features on the ground plane drifting with
  /// its foreshortening), propagated coherently along the chain
  /// (vo/geometry/world_covariance.h). 0: none. [0, 0.01).
  double world_rotation_sigma = 0.0;
  /// Tasks run at once inside one frame (issue 17, not in the seeds): the two
  /// images' pyramids and detections, chunks of the stereo matching. The
  /// output is byte for byte the same for any value; 1 starts no thread.
  /// [1, 64].
  int threads = 1;

  template <class V>
  void ForEachField(V& v) {
    v("min_inliers", min_inliers);
    v("max_refits", max_refits);
    v("refit_guard", refit_guard);
    v("refit_rejudge", refit_rejudge);
    v("fallback", fallback);
    v("prediction", prediction);
    v("model_refinement", model_refinement);
    v("max_track_age", max_track_age);
    v("add_tracking_covariance", add_tracking_covariance);
    v("acquisition", acquisition);
    v("acquire_ratio", acquire_ratio);
    v("hypothesis_gate", hypothesis_gate);
    v("weak_support_inliers", weak_support_inliers);
    v("retrack_gap_px", retrack_gap_px);
    v("max_retracks", max_retracks);
    v("stationary_gate", stationary_gate);
    v("stationary_points", stationary_points);
    v("blur_floor", blur_floor);
    v("world_scale_sigma", world_scale_sigma);
    v("world_rotation_sigma", world_rotation_sigma);
    v("threads", threads);
  }
  Status Validate() const;
};

class Pipeline;

/// Collects the camera, the stages and options, then Build()s a Pipeline.
class PipelineBuilder {
 public:
  PipelineBuilder();
  ~PipelineBuilder();
  PipelineBuilder(PipelineBuilder&&) noexcept;
  PipelineBuilder& operator=(PipelineBuilder&&) noexcept;

  PipelineBuilder& SetCamera(const StereoCamera& camera);
  PipelineBuilder& SetOptions(const PipelineOptions& options);
  /// PipelineOptions::threads alone (after FromConfig(): overrides the
  /// config's `pipeline: threads:`); checked by Build().
  PipelineBuilder& SetThreads(int threads);
  PipelineBuilder& SetDetector(std::unique_ptr<Detector> detector);
  PipelineBuilder& SetStereoMatcher(std::unique_ptr<StereoMatcher> matcher);
  PipelineBuilder& SetTracker(std::unique_ptr<Tracker> tracker);
  PipelineBuilder& AddOutlierRejector(std::unique_ptr<OutlierRejector> rejector);
  PipelineBuilder& AddMotionSolver(std::unique_ptr<MotionSolver> solver);
  /// The back end; default "none". One stereo head only (Build() refuses a
  /// refiner with window_frames() > 0 and extra heads).
  PipelineBuilder& SetRefiner(std::unique_ptr<Refiner> refiner);
  /// Adds another stereo head (e.g. a rear rig) whose left camera sits at
  /// T_ref_head in the reference (first) head's left camera frame. Each extra
  /// head gets its own detector, matcher, tracker and rejectors, created from
  /// the same config (FromConfig() is required); one motion fit runs over all
  /// heads' points in the reference frame (MotionEstimationFusion, Doc 6.5
  /// p.29). Solvers must use 3-D residuals. Use Pipeline::ProcessHeads().
  PipelineBuilder& AddHead(const StereoCamera& camera, const Eigen::Isometry3d& T_ref_head);

  /// Reads `plugins`, `pipeline`, `detector`, `stereo_matcher`, `tracker`,
  /// `outlier_rejectors`, `motion_solvers`, `refiner` from a config root (see
  /// configs/*.yaml); stages are created through the registries. Unknown
  /// top-level keys are errors.
  Status FromConfig(const ConfigNode& root);

  /// Validates the camera, that every required stage is present, and their
  /// compatibility (e.g. a descriptor tracker needs a describing detector).
  StatusOr<Pipeline> Build();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Runs the stages on a stereo sequence. Owns its stages; starts threads - 1
/// worker threads when `threads` > 1 (PipelineOptions), none otherwise.
/// Not thread-safe; move-only. Deterministic: the same frames and config give
/// bit-identical results.
class Pipeline {
 public:
  Pipeline(Pipeline&&) noexcept;
  Pipeline& operator=(Pipeline&&) noexcept;
  ~Pipeline();

  /// Processes the next frame. Errors (non-OK) only for unusable input
  /// (empty/wrong type/wrong size images); tracking failure is reported in
  /// MotionResult::success/failure_reason and the pipeline keeps going. The
  /// first frame returns success with identity motion.
  StatusOr<MotionResult> Process(const StereoFrame& frame);
  /// Multi-head version: frames[k] is head k's pair, frames[0] the reference
  /// head (whose index, timestamp and prior are used). Results, poses and
  /// covariance refer to the reference head's camera.
  StatusOr<MotionResult> ProcessHeads(const std::vector<StereoFrame>& frames);
  int num_heads() const;

  /// Pose of the latest frame in the first frame's camera frame.
  Eigen::Isometry3d T_world_curr() const;
  const StereoCamera& camera() const;
  /// Forgets the sequence (next frame is a first frame).
  void Reset();
  /// The effective configuration (every option, defaults included) as YAML
  /// that FromConfig() accepts.
  std::string EffectiveConfigYaml() const;
  /// Stereo features of the latest frame (for visualisation and tests).
  const std::vector<StereoFeature>& CurrentFeatures() const;

 private:
  friend class PipelineBuilder;
  struct Impl;
  explicit Pipeline(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vo
