// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The pixel-covariance floor of a frame pair whose sharpness differs
// (PipelineOptions::blur_floor; issue 16, "a blurred image reports a larger
// covariance"; not in the seeds).
//
// A corner found in a blurred image is not where the same corner is found in
// a sharp one: blur moves the detector's maximum and the matcher's peak by an
// amount that depends on the corner's shape, along the blur. Matching a sharp
// frame to a blurred one therefore errs by far more than either image's
// noise, and the fit absorbs much of that error (the residuals stay small:
// StreamFaults.MotionBlur, 15 px horizontal box blur on one room frame, best
// reported 3-5x too small a sigma in 3-D and in image space). Images blurred
// alike (a constant 3 px blur) do not err that way and get no floor.
//
// The measure, per axis: r = the larger of S_prev / S_curr and S_curr /
// S_prev, S the gain-normalised, noise-corrected gradient energy of the left
// image (detector/blur_measure.h MeasureAxisSharpness). Clean sequences stay
// below 1.5 frame to frame (150 frames at 2 DN: town 1.35, highway 1.31, rover
// 1.27, handheld 1.44; town + 4 DN + 3 px blur + 15 % gain 1.49; kitti-06
// 1.21), so an axis with r < 2 gets nothing and those runs are byte for byte
// the same. Above, the floor is sigma = blur_floor * (r - 1) px on that axis,
// capped at r = 20.
//
// Measured on the room sequence (1 DN; inliers' rms tracking error against
// the renderer's truth, 0.47 px unblurred; r on x): box blur 7 px r 4.5,
// 0.78 px; 15 px r 10.2, 3.3-3.6 px; Gaussian sigma 1.5 r 4.3, 0.57-1.31 px;
// sigma 3 r 9.7-10.8, 2.4-2.7 px. Part of that error is common to the pair's
// matches, so a floor at the rms alone (gain ~0.35) still left the motion
// 2-3 sigma off; best.yaml's 0.7 brings the pairs' squared Mahalanobis
// errors from 10-84 to 0.9-8.9 (one pair of 14 at 43): docs/results.md
// "Session 26".
#pragma once

#include <Eigen/Core>

#include "detector/blur_measure.h"

namespace vo {
namespace internal {

/// Per-axis standard deviation (px) to add to the current observations of a
/// pair with these sharpnesses; zero on an axis whose ratio is under 2.
Eigen::Vector2d BlurFloorSigma(const AxisSharpness& prev, const AxisSharpness& curr, double gain);

}  // namespace internal
}  // namespace vo
