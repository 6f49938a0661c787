// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Förstner interest operator with grid selection (Doc 6.5 p.6-9; Larry's
// FeaturesSelection / Int_forstner / SelectMinima).
//
// Interest measure (Doc 6.5 p.8): gradients gx = (p[x+1] − p[x−1]) / 2, gy alike;
// the structure tensor N = Σ_window [w² gx², w gx gy; w gx gy, gy²] (w =
// sqrt(horizontal_weight), Doc 6.5 p.9) and the score λmin(N), its smaller
// eigenvalue. The slide code takes the largest eigenvalue of N^-1 (= 1/λmin),
// scaled by the determinant and by 4, and keeps the smallest positive value;
// those scalings factor out, so maximising λmin selects the same pixels.
// Optionally the selected pixel is refined to subpixel by Förstner's corner
// estimate (the least-squares intersection of the edge lines in the window,
// p = N^-1 Σ g gᵀ x).
#pragma once

#include <memory>

#include "vo/config.h"
#include "vo/detector.h"
#include "vo/status.h"

namespace vo {

struct ForstnerOptions {
  int window = 5;       ///< structure-tensor window side, px, odd, 3..31
  int grid_rows = 10;   ///< cells down the image, >= 1 (Larry: 10x10)
  int grid_cols = 10;   ///< cells across the image, >= 1
  int border = 8;       ///< px kept free at every edge, >= window/2 + 1
  int max_features = 50;  ///< total (retained + new) features, >= 1 (Larry 50, Yang 200)
  double min_distance = 5.0;  ///< px, min distance of a new feature to retained/accepted ones, >= 0
  double horizontal_weight = 1.0;  ///< >= 1; gx² weighted by this (1 = off), Doc 6.5 p.9
  int retain_min = 0;   ///< 0 = off; if >= retain_min features are retained, detect nothing
  int refill_to = 0;    ///< with retain_min > 0: fill up to this many (>= retain_min), Doc 6.5 p.9
  double min_score = 1.0;  ///< minimum λmin, grey levels² summed over the window, > 0
  bool subpixel = true;    ///< Förstner corner refinement (within window/2+1 px, else kept integer)
  /// Sparse scenes (not in the seeds): when retained + new features are
  /// fewer than this after the grid pass, a second pass on a grid twice as
  /// fine (one per still-empty fine cell, strongest first) tops up to it,
  /// within max_features. 0 = off (Larry's one pass). >= 0.
  int min_features = 0;

  template <class V>
  void ForEachField(V& v) {
    v("window", window);
    v("grid_rows", grid_rows);
    v("grid_cols", grid_cols);
    v("border", border);
    v("max_features", max_features);
    v("min_distance", min_distance);
    v("horizontal_weight", horizontal_weight);
    v("retain_min", retain_min);
    v("refill_to", refill_to);
    v("min_score", min_score);
    v("subpixel", subpixel);
    v("min_features", min_features);
  }
  Status Validate() const {
    VO_VALIDATE(window >= 3 && window <= 31 && window % 2 == 1, "window", window);
    VO_VALIDATE(grid_rows >= 1, "grid_rows", grid_rows);
    VO_VALIDATE(grid_cols >= 1, "grid_cols", grid_cols);
    VO_VALIDATE(border >= window / 2 + 1, "border", border);
    VO_VALIDATE(max_features >= 1, "max_features", max_features);
    VO_VALIDATE(min_distance >= 0.0, "min_distance", min_distance);
    VO_VALIDATE(horizontal_weight >= 1.0, "horizontal_weight", horizontal_weight);
    VO_VALIDATE(retain_min >= 0, "retain_min", retain_min);
    VO_VALIDATE(retain_min == 0 || refill_to >= retain_min, "refill_to", refill_to);
    VO_VALIDATE(min_score > 0.0, "min_score", min_score);
    VO_VALIDATE(min_features >= 0, "min_features", min_features);
    return OkStatus();
  }
};

/// name() "forstner"; uses pyramid level 0 only.
StatusOr<std::unique_ptr<Detector>> MakeForstnerDetector(const ForstnerOptions& options = {});

/// The interest image λmin (CV_32F, same size as `image`, 0 outside the valid
/// area) — exposed for tests and visualisation. `image` must be CV_8UC1.
Status ForstnerInterestImage(const cv::Mat& image, const ForstnerOptions& options,
                             cv::Mat* interest);

}  // namespace vo
