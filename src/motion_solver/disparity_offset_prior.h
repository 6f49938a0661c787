// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The running Gaussian prior of the online disparity-offset self-calibration
// shared by ml and lm_cloud (ml.h estimate_disparity_offset): recursive least
// squares on one scalar delta (px). Each frame's solve starts from the
// committed prior; its posterior is held as pending and becomes the prior when
// a different frame's problem arrives (MotionProblem::frame_sequence), so the
// refits of one frame never count it twice.
//
// Deadband (disparity_offset_deadband, issue 16 / 12, session 23; not in the
// seeds): while the running estimate's magnitude is below it, a frame's fit is
// given the no-offset hypothesis, N(0, running sigma^2), instead of
// N(running estimate, running sigma^2); the frame's own evidence still
// updates the running estimate (its posterior is moved back by what centring
// the prior on 0 moved it), so a real offset leaves the band within a few
// frames and is then applied as before. Reason: on images with no offset the
// estimate settles on structure-dependent disparity errors of the matcher
// (-0.025 px on synthetic town, sigma 0.012), which a constant offset cannot
// model and which then bias the scale (docs/results.md "Session 23").
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace vo {
namespace internal {

/// The prior mean a fit is given: 0 (no offset) while |running| < deadband.
inline double DeadbandPriorMean(double running, double deadband) {
  return std::abs(running) < deadband ? 0.0 : running;
}

/// The running prior's posterior mean from a fit that was given the prior
/// mean `given` instead of `running` (information prior_info each): the fit's
/// estimate moved back by what the shift moved it, prior_info (running -
/// given) / posterior_info (exact for a linear fit); the fit's estimate itself
/// when given == running.
inline double RunningPosteriorMean(double fit, double running, double given, double prior_info,
                                   double posterior_info) {
  return given == running ? fit : fit + prior_info * (running - given) / posterior_info;
}

class DisparityOffsetPrior {
 public:
  /// Back to N(mean, sigma^2), nothing pending; `deadband` (px, >= 0; 0 = off)
  /// as in the file comment.
  void Reset(double mean, double sigma, double deadband = 0.0) {
    mean_ = mean;
    info_ = 1.0 / (sigma * sigma);
    deadband_ = deadband;
    has_pending_ = false;
  }
  /// The prior for the frame `key` (-1: every call is a new frame): a pending
  /// posterior of another frame is committed first.
  void Begin(std::int64_t key, double* mean, double* info) {
    if (has_pending_ && (key < 0 || key != pending_key_)) {
      mean_ = pending_mean_;
      info_ = pending_info_;
      has_pending_ = false;
    }
    given_mean_ = DeadbandPriorMean(mean_, deadband_);
    *mean = given_mean_;
    *info = info_;
  }
  /// A successful solve of frame `key` from the prior Begin gave: its
  /// estimate and its own information on delta (px^-2); the posterior's sigma
  /// is never below min_sigma. The posterior mean is the running prior's
  /// (RunningPosteriorMean; the fit's estimate itself outside the deadband).
  void Record(std::int64_t key, double delta, double frame_info, double min_sigma) {
    has_pending_ = true;
    pending_key_ = key;
    pending_mean_ = RunningPosteriorMean(delta, mean_, given_mean_, info_, info_ + frame_info);
    pending_info_ = std::min(info_ + frame_info, 1.0 / (min_sigma * min_sigma));
  }
  /// The latest estimate (the latest frame's posterior) and its sigma.
  double mean() const { return has_pending_ ? pending_mean_ : mean_; }
  double sigma() const { return 1.0 / std::sqrt(has_pending_ ? pending_info_ : info_); }

 private:
  double mean_ = 0.0, info_ = 1.0, deadband_ = 0.0;
  double given_mean_ = 0.0;  // the prior mean Begin gave the current frame
  bool has_pending_ = false;
  double pending_mean_ = 0.0, pending_info_ = 0.0;
  std::int64_t pending_key_ = -1;
};

}  // namespace internal
}  // namespace vo
