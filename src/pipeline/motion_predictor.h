// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Motion hypotheses and the fallback policy (Doc 6.5 p.5, p.20-21; issue 12).
// The primary hypothesis is the frame's prior, else the last motion
// (constant velocity) while tracking. When the primary's tracking is weak,
// or the last frame failed (a failed frame's fallback is never trusted as a
// prediction), alternates are tried: the rotation seen in the global image
// motion, zero motion, and (after a failure) the last good motion with a
// doubled uncertainty.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "pipeline/image_motion.h"
#include "vo/camera.h"
#include "vo/pipeline.h"
#include "vo/types.h"

namespace vo {
namespace internal {

struct MotionHypothesis {
  PredictionSource source = PredictionSource::kZeroMotion;
  bool prior_rotation = false;  ///< rotation from a rotation-only prior
  Eigen::Isometry3d T_prev_curr = Eigen::Isometry3d::Identity();
  Matrix6d covariance = Matrix6d::Identity();  ///< 1-sigma spread of the guess
};

class MotionPredictor {
 public:
  void Configure(const PipelineOptions& options) { options_ = options; }
  /// The time since the previous frame (s; <= 0 or non-finite: unknown).
  /// Constant velocity is a velocity: the last motion is scaled by the ratio
  /// of this interval to the last good frame's, so dropped frames and jittery
  /// clocks keep the prediction right.
  void BeginFrame(double dt) { dt_ = dt; }
  /// The primary hypothesis; false when there is none (lost, or first
  /// motion after a failure: acquire from the alternates).
  bool Primary(const MotionPrior& prior, MotionHypothesis* h) const;
  /// The alternates, without those that repeat `tried`.
  std::vector<MotionHypothesis> Alternates(const ImageShift& shift, const StereoCamera& camera,
                                           const std::vector<MotionHypothesis>& tried) const;
  /// The motions a real platform can have made this frame, for the
  /// plausibility gate: the prior or the constant-velocity motion, the
  /// image-motion rotation, and zero motion only while nothing is known of
  /// the motion (before the first good frame).
  std::vector<MotionHypothesis> Plausible(const MotionPrior& prior, const ImageShift& shift,
                                          const StereoCamera& camera) const;
  /// True when the primary's pre-fit inliers are enough to skip alternates.
  bool Accept(int prefit_inliers) const;
  void OnSuccess(const Eigen::Isometry3d& motion, int prefit_inliers);
  void OnFailure() { lost_ = true; }
  /// True once a frame has succeeded (a last good motion is known).
  bool has_history() const { return has_last_; }
  /// The motion reported and integrated for a failed frame, and its name
  /// ("prior", "constant_velocity", "identity").
  Eigen::Isometry3d Fallback(const MotionPrior& prior, std::string* name) const;
  /// The 1-sigma spread of the fallback `name` returned by Fallback().
  Matrix6d FallbackCovariance(const MotionPrior& prior, const std::string& name) const;
  void Reset();

 private:
  MotionHypothesis ConstantVelocity(double scale) const;
  MotionHypothesis ImageMotion(const ImageShift& shift, const StereoCamera& camera) const;
  Eigen::Isometry3d LastMotionScaled() const;
  PipelineOptions options_;
  double dt_ = 0.0, last_dt_ = 0.0;
  bool has_last_ = false;
  bool lost_ = false;
  Eigen::Isometry3d last_ = Eigen::Isometry3d::Identity();
  int reference_inliers_ = 0;
};

/// Smallest squared Mahalanobis distance of `estimate` from the hypotheses
/// (each with covariance Sigma_h + Sigma_estimate); +inf when there is none.
double MinHypothesisDistance2(const std::vector<MotionHypothesis>& hypotheses,
                              const Eigen::Isometry3d& estimate, const Matrix6d& covariance,
                              bool covariance_valid);

}  // namespace internal
}  // namespace vo
