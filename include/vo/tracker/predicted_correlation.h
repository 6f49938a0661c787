// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// "predicted_correlation": the JPL feature tracker (Doc 6.5 p.20-23, p.5).
//
// For every previous stereo feature (TrackerMode::kTrackIntoLeft):
//  1. Prediction (Doc 6.5 p.20-21, p.5): p_curr = T_prev_curr_predicted^-1 p_prev,
//     projected into the current left image; skipped when behind the camera or
//     outside the image. The search window half-size per axis is
//     clamp(sigma_multiplier * sigma_px + window_margin, min_search_half,
//     max_search_half), sigma_px from the 2x2 pixel covariance
//       Sigma_uv = J_proj (R Sigma_p R^T + J_delta Sigma_pred J_delta^T) J_proj^T,
//     J_delta = d p_curr / d delta = [ [p_curr]x  -I ] for the right perturbation
//     of types.h, Sigma_p = StereoFeature::covariance.
//  2. Coarse-to-fine correlation (MatchOneAffineFeature, Doc 6.5 p.13): at each
//     level of `levels` (coarse first) an odd template from the PREVIOUS left
//     pyramid around the previous position is correlated (nav_corimg) over the
//     CURRENT left pyramid around the predicted / previously found position.
//     The first level's window is the level-0 window shrunk by 2^level (at
//     least 2 px); later levels search +-next_level_margin around the scaled-up
//     result. A failed or low-score (< min_score) match at any level loses the
//     feature.
//  3. Local homography refinement (computeLocalHomography, Doc 6.5 p.22-23):
//     helper pixels from the (-4,-4)..(7,7) window around the feature are
//     correlated in reading order until two with score > helper_min_score
//     (and not collinear with the feature) are found; with the feature they
//     fix an affine warp (the two projective terms start at 0). The warp
//     (8-parameter homography, or 6-parameter affine, plus intensity gain and
//     bias) is refined by Levenberg-Marquardt on the intensity residual of the
//     previous patch, level by level over `refine_levels`. The refined position
//     replaces the correlation result only if the pseudo-normalised correlation
//     of the warped patch is >= refine_min_score and it moved less than
//     max_refine_shift px; its covariance is then 2 sigma_r^2 (J^T J)^-1
//     restricted to the translation (see predicted_correlation.cpp).
//
// Output: curr_left[i] = position of prev.stereo[matches[i].prev] in the
// current left image (level-0 pixels), covariance in px^2, score = final
// correlation score. Lost features are simply absent.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vo/config.h"
#include "vo/status.h"
#include "vo/tracker.h"

namespace vo {

struct PredictedCorrelationOptions {
  /// Pyramid levels searched, coarse to fine, strictly decreasing, each in
  /// [0, 8]; level 0 = full resolution. RequiredPyramidLevels() = max + 1.
  std::vector<int> levels = {2, 1, 0};
  int template_size = 11;          ///< correlation template side, px, odd, [5, 41]
  int min_search_half = 4;         ///< level-0 search half-window lower clamp, px, >= 2
  int max_search_half = 128;       ///< level-0 search half-window upper clamp, px, >= min
  double sigma_multiplier = 3.0;   ///< k in k * sigma_px, > 0
  double window_margin = 2.0;      ///< px added to k * sigma_px, >= 0
  /// Minimum nav_corimg score per PYRAMID LEVEL: min_score[k] applies at level
  /// k, levels past the end use the last value; each in [-1, 1], non-empty.
  /// Coarse levels only have to land within +-next_level_margin, and their
  /// large footprint decorrelates first under rotation/scale (Doc 6.5 p.23),
  /// so they accept lower scores; the final level decides.
  std::vector<double> min_score = {0.7, 0.6, 0.5};
  int next_level_margin = 3;       ///< +-px around 2x the coarser result (Doc 6.5 p.13), [2, 32]
  std::string refine = "homography";  ///< "homography" | "affine" | "none"
  /// Levels at which the warp is refined by LM, coarse to fine, strictly
  /// decreasing, each must be one of `levels`.
  std::vector<int> refine_levels = {1, 0};
  int refine_patch_size = 15;      ///< side of the LM patch, px, odd, [5, 41]
  int helper_window_min = -4;      ///< helper offsets start, px (Doc 6.5 p.22), <= -1
  int helper_window_max = 7;       ///< helper offsets end, px (Doc 6.5 p.22), >= 1
  double helper_min_score = 0.8;   ///< helper accepted when score > this, [-1, 1]
  int helper_search_half = 2;      ///< helper search +-px around the feature's motion, [2, 16]
  /// Minimum |d1 x d2| (px^2) of the two helper offsets, so that the 3-point
  /// affine initialisation is not degenerate, >= 0.
  double helper_min_area = 12.0;
  double refine_min_score = 0.85;  ///< accept refinement when warped-patch score >= this, [-1, 1]
  double max_refine_shift = 1.5;   ///< px, reject a refinement moving farther than this from correlation, > 0
  int max_iterations = 15;         ///< LM iterations per level, [1, 200]
  /// Early exits of that LM (issue 17; not in the seeds, whose mrqmin runs
  /// its iterations or stops on a tiny step): a level ends after an accepted
  /// step that lowers the cost by less than cost_tolerance of it (0 = off),
  /// or after max_rejections rejected steps in a row (0 = off: until lambda
  /// exceeds 1e8 or the iterations run out). On kitti-06 the LM rejected 49459
  /// trial steps against 26804 accepted ones, mostly at the end of a level.
  double cost_tolerance = 0.0;     ///< [0, 1)
  int max_rejections = 0;          ///< [0, 200]
  /// Floor of the residual sigma used for the refined covariance, grey levels
  /// (8-bit quantisation alone is 0.29), > 0.
  double min_noise_sigma = 0.5;

  template <class V>
  void ForEachField(V& v) {
    v("levels", levels);
    v("template_size", template_size);
    v("min_search_half", min_search_half);
    v("max_search_half", max_search_half);
    v("sigma_multiplier", sigma_multiplier);
    v("window_margin", window_margin);
    v("min_score", min_score);
    v("next_level_margin", next_level_margin);
    v("refine", refine);
    v("refine_levels", refine_levels);
    v("refine_patch_size", refine_patch_size);
    v("helper_window_min", helper_window_min);
    v("helper_window_max", helper_window_max);
    v("helper_min_score", helper_min_score);
    v("helper_search_half", helper_search_half);
    v("helper_min_area", helper_min_area);
    v("refine_min_score", refine_min_score);
    v("max_refine_shift", max_refine_shift);
    v("max_iterations", max_iterations);
    v("cost_tolerance", cost_tolerance);
    v("max_rejections", max_rejections);
    v("min_noise_sigma", min_noise_sigma);
  }
  Status Validate() const;
};

/// Creates the "predicted_correlation" tracker (Validate() errors are returned).
StatusOr<std::unique_ptr<Tracker>> MakePredictedCorrelationTracker(
    const PredictedCorrelationOptions& options = {});

}  // namespace vo
