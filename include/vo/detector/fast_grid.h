// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Adaptive-grid FAST detector (Johansson 2.4, 3.4.1): OpenCV's FAST with
// non-maximum suppression runs in each of grid_rows x grid_cols sub-frames;
// every sub-frame keeps its OWN threshold per image side, adapted from frame to
// frame toward `target_per_cell` detections (threshold multiplied or divided by
// `adapt_factor`, clamped to [min_threshold, max_threshold]). This keeps the
// features spread over the image and their number roughly constant under
// global or local lighting changes. Optional BRIEF descriptors (3.5.1).
#pragma once

#include <memory>
#include <string>

#include "vo/config.h"
#include "vo/descriptor/brief.h"
#include "vo/detector.h"
#include "vo/status.h"

namespace vo {

struct FastGridOptions {
  int grid_rows = 4;              ///< sub-frames down the image, [1, 64]
  int grid_cols = 8;              ///< sub-frames across the image, [1, 64]
  int target_per_cell = 25;       ///< wanted FAST detections per sub-frame, >= 1
  /// The target where corners come from pyramid level 1 or above (detect_level
  /// auto on blurred images, or fixed >= 1): 0 = target_per_cell (issue 17,
  /// session 20: johansson keeps 32 there and takes 28 on sharp images).
  int coarse_target_per_cell = 0;
  int max_per_cell = 50;          ///< strongest kept per sub-frame, >= both targets
  int max_features = 1500;        ///< total cap after merging (strongest first), >= 1
  int initial_threshold = 20;     ///< FAST intensity threshold at start/Reset, grey levels
  int min_threshold = 3;          ///< lower clamp, [1, 254]
  int max_threshold = 120;        ///< upper clamp, [min_threshold, 254]
  double adapt_factor = 1.25;     ///< per-frame multiply/divide step, (1, 4]
  double adapt_tolerance = 0.2;   ///< no change while count within target*(1 +- tol), [0, 1)
  /// Not in the thesis (issue 12, acquisition): on the first frame of a side
  /// (after construction, Reset or a change of image size) a sub-frame with
  /// fewer than target*(1 - tol) corners detects again, its threshold divided
  /// by adapt_factor each time, until its count reaches that or the threshold
  /// min_threshold, instead of one step per frame from initial_threshold.
  /// Cells with too many corners adapt as usual (one step per frame).
  /// false = the thesis: a 3 px blurred town start gave 19-44 corners on
  /// frame 0 and reached the steady ~500 only after 4-6 frames.
  bool settle_first_frame = false;
  bool nonmax_suppression = true; ///< OpenCV FAST non-max suppression
  int fast_type = 16;             ///< 16 (9/16), 12 (7/12) or 8 (5/8) pixel circle
  int border = 4;                 ///< px kept free at the edges, >= 3 (more if BRIEF needs it)
  double min_distance = 6.0;      ///< px; new features this close to a retained one are skipped, >= 0
  std::string descriptor = "brief";  ///< "brief" | "none"
  int brief_patch_size = 48;      ///< see BriefOptions::patch_size
  double brief_sigma = 2.0;       ///< see BriefOptions::smoothing_sigma
  int brief_seed = 12345;         ///< see BriefOptions::seed
  /// Pyramid level the corners are detected and described at (not in the
  /// thesis; issue 12, blurred images). 0 = full resolution (the thesis);
  /// -1 = "auto": the finest level whose image is not oversampled, from the
  /// left image's noise-corrected blur ratio q_L = sqrt(S_{L+1} / S_L)
  /// (S_L: mean squared first difference at level L minus the pixel noise's
  /// share, noise estimated per frame; src/detector/blur_measure.h): ~1 for a
  /// sharp image with or without noise, -> 2 as the blur grows; up while
  /// q > auto_blur_ratio, at most max_level; the level changes only after 3
  /// frames that agree, and the right image uses the left's. Positions are
  /// returned in level-0 pixels with their covariance scaled by 4^L.
  /// Measured on kitti-06 (docs/results.md "Session 6"): q_0 <= 1.09 sharp or
  /// with 4 DN noise, 1.59-1.73 at 1.5 px blur, 1.74-1.93 at 3 px blur + 4 DN;
  /// level 1 is better than level 0 at 3 px blur and worse at 1.5 px, and level
  /// 2 worse than 1 at 3 px: hence 1.8 and max_level 1.
  int detect_level = 0;           ///< [-1, 3]
  int max_level = 1;              ///< auto's highest level, [1, 3]
  double auto_blur_ratio = 1.8;   ///< (1, 2)
  /// auto: a level already in use is kept while q > this (hysteresis; kitti-06
  /// at 3 px blur + 4 DN has q_0 1.74-1.94 frame to frame), (1, auto_blur_ratio]
  double auto_blur_ratio_down = 1.65;

  template <class V>
  void ForEachField(V& v) {
    v("grid_rows", grid_rows);
    v("grid_cols", grid_cols);
    v("target_per_cell", target_per_cell);
    v("coarse_target_per_cell", coarse_target_per_cell);
    v("max_per_cell", max_per_cell);
    v("max_features", max_features);
    v("initial_threshold", initial_threshold);
    v("min_threshold", min_threshold);
    v("max_threshold", max_threshold);
    v("adapt_factor", adapt_factor);
    v("adapt_tolerance", adapt_tolerance);
    v("settle_first_frame", settle_first_frame);
    v("nonmax_suppression", nonmax_suppression);
    v("fast_type", fast_type);
    v("border", border);
    v("min_distance", min_distance);
    v("descriptor", descriptor);
    v("brief_patch_size", brief_patch_size);
    v("brief_sigma", brief_sigma);
    v("brief_seed", brief_seed);
    v("detect_level", detect_level);
    v("max_level", max_level);
    v("auto_blur_ratio", auto_blur_ratio);
    v("auto_blur_ratio_down", auto_blur_ratio_down);
  }
  Status Validate() const {
    VO_VALIDATE(grid_rows >= 1 && grid_rows <= 64, "grid_rows", grid_rows);
    VO_VALIDATE(grid_cols >= 1 && grid_cols <= 64, "grid_cols", grid_cols);
    VO_VALIDATE(target_per_cell >= 1, "target_per_cell", target_per_cell);
    VO_VALIDATE(coarse_target_per_cell >= 0, "coarse_target_per_cell", coarse_target_per_cell);
    VO_VALIDATE(max_per_cell >= target_per_cell && max_per_cell >= coarse_target_per_cell,
                "max_per_cell", max_per_cell);
    VO_VALIDATE(max_features >= 1, "max_features", max_features);
    VO_VALIDATE(min_threshold >= 1 && min_threshold <= 254, "min_threshold", min_threshold);
    VO_VALIDATE(max_threshold >= min_threshold && max_threshold <= 254, "max_threshold",
                max_threshold);
    VO_VALIDATE(initial_threshold >= min_threshold && initial_threshold <= max_threshold,
                "initial_threshold", initial_threshold);
    VO_VALIDATE(adapt_factor > 1.0 && adapt_factor <= 4.0, "adapt_factor", adapt_factor);
    VO_VALIDATE(adapt_tolerance >= 0.0 && adapt_tolerance < 1.0, "adapt_tolerance",
                adapt_tolerance);
    VO_VALIDATE(fast_type == 16 || fast_type == 12 || fast_type == 8, "fast_type", fast_type);
    VO_VALIDATE(border >= 3, "border", border);
    VO_VALIDATE(min_distance >= 0.0, "min_distance", min_distance);
    VO_VALIDATE(descriptor == "brief" || descriptor == "none", "descriptor", descriptor);
    VO_VALIDATE(detect_level >= -1 && detect_level <= 3, "detect_level", detect_level);
    VO_VALIDATE(max_level >= 1 && max_level <= 3, "max_level", max_level);
    VO_VALIDATE(auto_blur_ratio > 1.0 && auto_blur_ratio < 2.0, "auto_blur_ratio", auto_blur_ratio);
    VO_VALIDATE(auto_blur_ratio_down > 1.0 && auto_blur_ratio_down <= auto_blur_ratio,
                "auto_blur_ratio_down", auto_blur_ratio_down);
    BriefOptions b;
    b.patch_size = brief_patch_size;
    b.smoothing_sigma = brief_sigma;
    b.seed = brief_seed;
    return b.Validate();
  }
};

/// The "fast_grid" detector's own interface, returned by MakeFastGridDetector
/// (one created by name from a config is this type too): a Detector plus a
/// read-only view of its adaptive state, for tests and diagnostics.
class FastGridDetector : public Detector {
 public:
  /// Current threshold of sub-frame (row, col) for `side` (the one the NEXT
  /// Detect() uses).
  virtual double threshold(ImageSide side, int row, int col) const = 0;
  /// Pyramid level of the last detection (-1 before the first).
  virtual int detect_level() const = 0;
  /// Raw FAST detections per sub-frame in the last Detect() of `side`
  /// (row-major, grid_rows * grid_cols entries; empty before the first call).
  virtual const std::vector<int>& last_cell_counts(ImageSide side) const = 0;
};

/// Creates the "fast_grid" detector (Validate() errors are returned).
StatusOr<std::unique_ptr<FastGridDetector>> MakeFastGridDetector(const FastGridOptions& options = {});

}  // namespace vo
