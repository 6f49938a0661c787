// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Temporal descriptor matching (Johansson 3.6, 3.7.1): the previous frame's
// stereo features are matched to the current frame's stereo features by BRIEF
// Hamming distance, linking the four images prev-left, prev-right, curr-left,
// curr-right: a candidate must lie inside a box (default 50 px, "features are
// never more than 50 pixels away from its position in the previous frame") in
// the left AND in the right image, and both the left and the right descriptors
// must agree (distance <= max_distance each). The cost is the sum of the two
// distances; the best candidate must pass a ratio test and be the mutual best.
// Optionally the box is centred on the prediction: p_curr =
// T_prev_curr_predicted.inverse() * p_prev projected into both images.
// Output: TemporalMatch {prev, curr}, indices into the stereo vectors. Track
// ids are propagated by the pipeline, not here.
#pragma once

#include <cmath>
#include <memory>
#include <string>

#include "vo/config.h"
#include "vo/tracker.h"

namespace vo {

struct BriefTemporalOptions {
  double max_displacement = 50.0;  ///< px, box half size in each image (Johansson 3.7.1), > 0
  int max_distance = 64;           ///< Hamming bits (of 256) per image pair, [0, 256]
  double ratio = 0.9;              ///< best cost <= ratio * second best; 1 disables, (0, 1]
  bool mutual = true;              ///< the current feature's best previous one must be this one
  bool check_right = true;         ///< also require the right images to agree (4-image link)
  bool use_prediction = true;      ///< centre the box on the predicted projection
  /// Box growth with the prediction's uncertainty (issue 12; not in the
  /// thesis): each feature's half box per axis is
  /// clamp(box_sigma_multiplier * sigma_px, max_displacement, max_box_half),
  /// sigma_px the predicted pixel's standard deviation from the prediction
  /// covariance and the point's own (as in the JPL tracker, Doc 6.5 p.21).
  /// 0 = the thesis' fixed box. >= 0.
  double box_sigma_multiplier = 0.0;
  double max_box_half = 150.0;     ///< px, >= max_displacement
  /// Sub-pixel re-measurement of each match (not in the thesis; issue 12,
  /// blurred images): "none" (the thesis: the current FAST corner as found)
  /// or "patch": the previous left feature's refine_window^2 patch is found
  /// again in the current left image by zero-mean SSD over +-refine_search px
  /// around the matched corner plus a parabola per axis
  /// (src/correlation/patch_refine.h); the correction goes out as
  /// TrackingOutput::curr_offset, and a match whose minimum lies on the edge
  /// of the search is dropped (the descriptor and the patch disagree).
  /// "auto": "patch" when either frame's left features were detected above
  /// level 0 (FeatureSet::level: a blurred image), else "none".
  /// "lk": Lucas-Kanade instead of the SSD search (src/correlation/
  /// lucas_kanade.h: translation, bicubic, corrected for pixel locking; the
  /// refiner of nav_corimg): the previous left feature's refine_window^2
  /// patch (centred on its rounded position) is moved from the matched
  /// corner by Gauss-Newton; dropped when it fails or ends more than
  /// refine_search px from the corner on an axis. Interpolating, so the
  /// correction is not tied to the pixel grid as a parabola's is (issue 12:
  /// a stop's sub-pixel image motion is shared by every feature).
  std::string refine = "none";
  /// Near-stationary frames (issue 12, stops): when slow_refine is not
  /// "none", the predicted translation (constant velocity or the frame's
  /// prior; not a zero-motion guess) is shorter than slow_step m and both
  /// frames' left features are at level 0 (sharp images), the matches are
  /// re-measured with slow_refine ("patch" | "lk") instead of `refine`. On
  /// blurred frames (level-1 corners) `refine` decides: there Lucas-Kanade at
  /// level 0 measured worse than the SSD patch (docs/results.md "Session 15").
  /// At a stop every feature's image motion is the same sub-pixel amount, so
  /// an error tied to the pixel grid is common to all of them and
  /// does not average out (town seed 3's stop: 4-7 mm per standing frame at
  /// 1.2 mm sigma); in motion the grid phases differ from feature to feature.
  std::string slow_refine = "none";
  double slow_step = 0.05;         ///< m, > 0
  /// The right observation too (issue 12, stops; not in the thesis): "none"
  /// (the current right corner moves with the left correction, so the current
  /// disparity is the current frame's own stereo match), "slow" (when a
  /// match is re-measured and the measured predicted step is under slow_step,
  /// sharp or blurred) or "all" (whenever a match is re-measured): the
  /// previous right feature's patch is re-found in the current right image by
  /// the frame's method, and the pipeline moves the right observation by that
  /// (TrackingOutput::curr_right_offset, the point re-triangulated). Both
  /// current observations are then the previous ones plus a measured image
  /// motion, so a small step's estimate no longer carries two independent
  /// stereo measurements: on sharp images their integer disparities put
  /// 3-5 mm into standing frames (town seed 3, frames 145-148, 1.2 mm sigma).
  /// Where the right patch is not found the right moves with the left.
  std::string refine_right = "none";
  int refine_window = 15;          ///< px, odd, [3, 41]
  int refine_search = 5;           ///< px, [1, 16]

  template <class V>
  void ForEachField(V& v) {
    v("max_displacement", max_displacement);
    v("max_distance", max_distance);
    v("ratio", ratio);
    v("mutual", mutual);
    v("check_right", check_right);
    v("use_prediction", use_prediction);
    v("box_sigma_multiplier", box_sigma_multiplier);
    v("max_box_half", max_box_half);
    v("refine", refine);
    v("slow_refine", slow_refine);
    v("slow_step", slow_step);
    v("refine_right", refine_right);
    v("refine_window", refine_window);
    v("refine_search", refine_search);
  }
  Status Validate() const {
    VO_VALIDATE(max_displacement > 0.0, "max_displacement", max_displacement);
    VO_VALIDATE(max_distance >= 0 && max_distance <= 256, "max_distance", max_distance);
    VO_VALIDATE(ratio > 0.0 && ratio <= 1.0, "ratio", ratio);
    VO_VALIDATE(box_sigma_multiplier >= 0.0 && box_sigma_multiplier <= 100.0,
                "box_sigma_multiplier", box_sigma_multiplier);
    VO_VALIDATE(max_box_half >= max_displacement && max_box_half <= 4096.0, "max_box_half",
                max_box_half);
    VO_VALIDATE(refine == "none" || refine == "patch" || refine == "auto" || refine == "lk",
                "refine", refine);
    VO_VALIDATE(slow_refine == "none" || slow_refine == "patch" || slow_refine == "lk",
                "slow_refine", slow_refine);
    VO_VALIDATE(std::isfinite(slow_step) && slow_step > 0.0, "slow_step", slow_step);
    VO_VALIDATE(refine_right == "none" || refine_right == "slow" || refine_right == "all",
                "refine_right", refine_right);
    VO_VALIDATE(refine_window >= 3 && refine_window <= 41 && refine_window % 2 == 1,
                "refine_window", refine_window);
    VO_VALIDATE(refine_search >= 1 && refine_search <= 16, "refine_search", refine_search);
    return OkStatus();
  }
};

/// Creates the "brief_temporal" tracker (TrackerMode::kMatchStereoFeatures).
StatusOr<std::unique_ptr<Tracker>> MakeBriefTemporalTracker(
    const BriefTemporalOptions& options = {});

}  // namespace vo
