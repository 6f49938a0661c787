// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Pyramid correlation stereo matcher (Doc 6.5 p.10-13, 16-18; Yang's
// FeaturesStereoMatch / MatchOneAffineFeature / FeaturesRayGaps / FeaturesCov).
//
// For each left feature: the epipolar line from camera.FundamentalLeftRight()
// (general line code; a horizontal line gets a ±epipolar_margin band, a vertical
// one a ±margin column band) bounds a search box over the disparity range
// [fx b / max_range, fx b / min_range]; nav_corimg searches it coarse to fine
// over `levels`; each finer level searches 2 x the recovered move ± margin
// (Doc 6.5 p.13). Ray gaps (Doc 6.5 p.16-17): rays through both pixels, their
// closest-approach points projected into both images; a Manhattan gap above
// the threshold rejects; p_cam is the midpoint.
//
// Covariances (Sigma, never the inverse; Doc 6.5 p.16 "find/use Sigma"):
// * nav_corimg's Sigma_d is the covariance of the RELATIVE right-minus-left
//   offset; each observation gets Sigma_d / 2 + pixel_sigma_floor² I (so the
//   two together reproduce Sigma_d), scaled by 4^L from the finest level L used.
// * p_cam's 3x3 Sigma = J diag(Sigma_left, Sigma_right) Jᵀ with J = d p_cam /
//   d(uL, vL, uR, vR) of the midpoint triangulation (numerical central
//   differences), metres².
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "vo/config.h"
#include "vo/correlation/nav_corimg.h"
#include "vo/stereo_matcher.h"

namespace vo {

struct PyramidCorrelationOptions {
  /// Pyramid levels searched, coarse to fine, strictly decreasing, >= 0
  /// (Yang {1, 0}, Olson {4, 2, 0}). RequiredPyramidLevels() = levels[0] + 1.
  std::vector<int> levels = {2, 1, 0};
  int template_size = 11;         ///< px, odd, 5..41, same at every level
  double min_range = 1.0;         ///< m, > 0: sets the largest disparity
  double max_range = 1000.0;      ///< m, > min_range: sets the smallest disparity
  double epipolar_margin = 5.0;   ///< px at level 0 above/below the epipolar line, >= 0 (p.12)
  /// Minimum nav_corimg score at each level (one value = all levels, else one
  /// per entry of `levels`), each in [-1, 1].
  std::vector<double> min_score = {0.7};
  double next_level_margin = 5.0;  ///< px around 2 x recovered move, >= 1 (p.13)
  int min_window = 4;              ///< positions, >= 1: smallest search box side (p.13)
  double ray_gap_threshold = 1.0;  ///< px, Manhattan gap of closest points, > 0 (p.17)
  double pixel_sigma_floor = 0.02; ///< px, added in quadrature to each 2-D sigma, >= 0
  double covariance_scale = 1.0;   ///< nav_corimg covariance_scale, > 0
  int refine_iterations = 10;      ///< nav_corimg Lucas-Kanade iterations at level 0, [0, 50]

  template <class V>
  void ForEachField(V& v) {
    v("levels", levels);
    v("template_size", template_size);
    v("min_range", min_range);
    v("max_range", max_range);
    v("epipolar_margin", epipolar_margin);
    v("min_score", min_score);
    v("next_level_margin", next_level_margin);
    v("min_window", min_window);
    v("ray_gap_threshold", ray_gap_threshold);
    v("pixel_sigma_floor", pixel_sigma_floor);
    v("covariance_scale", covariance_scale);
    v("refine_iterations", refine_iterations);
  }
  Status Validate() const;
};

/// name() "pyramid_correlation".
StatusOr<std::unique_ptr<StereoMatcher>> MakePyramidCorrelationMatcher(
    const PyramidCorrelationOptions& options = {});

}  // namespace vo
