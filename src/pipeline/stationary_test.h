// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The zero-translation decision (issue 12, stops): can the fitted motion be
// told, on the frame's own inliers, from the same rotation with no
// translation at all? Not in the seeds (they estimate every frame's motion;
// at a stop that estimate is noise, 1-5 cm on blurred noisy images, see
// docs/robustness.md). A car at a stop still pitches as it settles, so the
// rotation is kept and only the translation is tested.
//
// A nested-model F test in image space, with the pixel noise taken from the
// fit's own residuals (no trust in any stage's covariance is needed): the
// image residuals q_i - pi(T_curr_prev X_i), q_i the current (uL, vL, uR, vR)
// and X_i the previous 3-D point, minimised (Gauss-Newton from the fitted
// motion) once over the whole motion (C1) and once over a rotation about the
// camera centre alone (C0); m = 4 n values, s^2 = C1 / (m - 6), and
//   lambda = (C0 - C1) / s^2,
// about chi^2_3 when the platform did not translate and the pixel errors are
// independent. lambda <= gate: the data cannot tell t from zero, and zero is
// reported. The errors of blurred, noisy images are not independent (stops
// of town + 4 DN + 3 px blur, measured with the simulator's old correlated
// noise: lambda median 8-27, up to 120), so the gate is set by measurement,
// not from the chi^2 table (pipeline.h stationary_gate). Cost: 90 us on a
// moving frame of 200 inliers, 61 us on a still one (stationary_benchmark).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "vo/camera.h"
#include "vo/types.h"

namespace vo {
namespace internal {

struct StationaryVerdict {
  bool stationary = false;
  double lambda = 0.0;  ///< the statistic above (0 when not computed)
  int used = 0;         ///< inliers that entered it
  /// When stationary: the rotation that best explains the images without
  /// translation (R of T_prev_curr).
  Eigen::Matrix3d R_prev_curr = Eigen::Matrix3d::Identity();
};

/// Entries [0, count) of P, Q, inlier (one head's, in its own camera);
/// inlier[i] != 0 counts. Fewer than 4 usable points: not stationary.
/// T_prev_curr is the fitted motion; stationary means "no translation".
StationaryVerdict TestStationary(const std::vector<StereoFeature>& P,
                                 const std::vector<StereoFeature>& Q,
                                 const std::vector<std::uint8_t>& inlier, std::size_t count,
                                 const StereoCamera& camera, const Eigen::Isometry3d& T_prev_curr,
                                 double gate);

}  // namespace internal
}  // namespace vo
