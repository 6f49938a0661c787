// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The running Gaussian prior of the online disparity-offset self-calibration
// shared by ml and lm_cloud (ml.h estimate_disparity_offset): recursive least
// squares on one scalar delta (px). Each frame's solve starts from the
// committed prior; its posterior is held as pending and becomes the prior when
// a different frame's problem arrives (MotionProblem::frame_sequence), so the
// refits of one frame never count it twice.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace vo {
namespace internal {

class DisparityOffsetPrior {
 public:
  /// Back to N(mean, sigma^2), nothing pending.
  void Reset(double mean, double sigma) {
    mean_ = mean;
    info_ = 1.0 / (sigma * sigma);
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
    *mean = mean_;
    *info = info_;
  }
  /// A successful solve of frame `key`: its estimate and its own information
  /// on delta (px^-2); the posterior's sigma is never below min_sigma.
  void Record(std::int64_t key, double delta, double frame_info, double min_sigma) {
    has_pending_ = true;
    pending_key_ = key;
    pending_mean_ = delta;
    pending_info_ = std::min(info_ + frame_info, 1.0 / (min_sigma * min_sigma));
  }
  /// The latest estimate (the latest frame's posterior) and its sigma.
  double mean() const { return has_pending_ ? pending_mean_ : mean_; }
  double sigma() const { return 1.0 / std::sqrt(has_pending_ ? pending_info_ : info_); }

 private:
  double mean_ = 0.0, info_ = 1.0;
  bool has_pending_ = false;
  double pending_mean_ = 0.0, pending_info_ = 0.0;
  std::int64_t pending_key_ = -1;
};

}  // namespace internal
}  // namespace vo
