// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// A tracker's sub-pixel corrections of a current stereo feature
// (TrackingOutput::curr_offset / curr_right_offset) applied to it, on a
// rectified pinhole pair, and the covariance of such a shift when it is not
// known. Used by the front end when it keeps a match.
#pragma once

#include <Eigen/Core>

#include "vo/camera.h"
#include "vo/types.h"

namespace vo {
namespace internal {

/// curr_offset: both observations move by `o` (the disparity, hence the
/// depth, kept) and the point sideways with them.
void ShiftObservation(const Eigen::Vector2d& o, const StereoCamera& camera, StereoFeature* q);

/// curr_right_offset, after ShiftObservation by the left's offset: the right
/// observation moves by `dr` (its own correction minus the left's) and the
/// point is triangulated again. On a rectified pinhole X, Y and Z all scale
/// with 1 / disparity, so p_cam scales by s = d / d'; its covariance, depth
/// dominated (Z = fx b / d), by s^4. Returns false, q untouched, when the old
/// or the new disparity is not positive (the disparity then stays the
/// left's shift).
bool ShiftRightObservation(const Eigen::Vector2d& dr, StereoFeature* q);

/// An unknown shift of covariance S (px^2) common to both observations (the
/// right match follows the content at the left pixel, so the disparity is
/// kept): S joins each observation's covariance and moves the point sideways
/// by Z/f per pixel. Nothing when S or the depth is not finite and positive.
void AddCommonShiftCovariance(const Eigen::Matrix2d& S, const StereoCamera& camera,
                              StereoFeature* q);

}  // namespace internal
}  // namespace vo
