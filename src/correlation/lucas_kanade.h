// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Translation-only Lucas-Kanade refinement with bicubic interpolation and a
// correction for pixel locking, shared by nav_corimg (Doc 6.5 p.19) and
// brief_temporal's `refine: lk`.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace vo {
namespace internal {

// Lucas-Kanade translation refinement of the template's top-left position `p`
// in `search` (Doc 6.5 p.19 asks whether KL beats the parabola: it does, the
// parabola is biased by the window's uneven gradient energy, ~0.1 px on 11x11
// patches). Gauss-Newton on the zero-mean SSD with bicubic interpolation of the
// search image.
//
// Noise correction (measured in tests/correlation/nav_corimg_test.cpp). Plain
// LK on noisy images "pixel-locks": interpolating the search image at a
// fraction t averages its noise, so the expected SSD is
//   E[Σe²] = signal SSD + (n − 1) σ² (1 + W(t)),  W(t) = Σw_x(t_x)² Σw_y(t_y)²
// (w = the cubic weights; W = 1 at integer positions, 0.41 at half pixels),
// and minimising Σe² pulls the estimate toward half pixels by ~σ² |∇W| / 2g²
// px (0.3 px at 10 DN on 11x11 templates). We minimise Σe² − (n − 1) σ̂² W(t)
// instead, whose expectation is the signal SSD alone; σ̂² is re-estimated from
// the residual each iteration. The same noise inflates JᵀJ by
// (n − 1) σ² diag(Σdw_x² Σw_y², Σw_x² Σdw_y²), which is removed for the
// covariance. Returns false when the interpolation support would leave the
// search image or the system is singular (nav_corimg then keeps its parabola).
struct LucasKanadeResult {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();  ///< refined top-left position
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();  ///< of p, px²
};

/// `templ` and `search` CV_8UC1; `p` the template's top-left start position in
/// `search` (px); at most `iterations` Gauss-Newton steps.
bool RefineLucasKanade(const cv::Mat& templ, const cv::Mat& search, Eigen::Vector2d p,
                       int iterations, LucasKanadeResult* out);

/// Gauss-Newton steps RefineMatchLucasKanade's callers (brief_temporal,
/// brief_stereo) allow: a match starts within a pixel of its answer.
constexpr int kMatchLucasKanadeIterations = 10;

/// A descriptor match re-measured by Lucas-Kanade (brief_temporal `refine:
/// lk`, brief_stereo `subpixel: lk`): the window x window patch of `ref`
/// centred on the rounded ref_uv starts where the match puts it (guess_uv
/// minus the same sub-pixel offset) and moves by RefineLucasKanade in `img`;
/// *refined = where ref_uv's point lies in `img`. False, *refined untouched,
/// when the patch leaves `ref`, the refinement fails or ends more than
/// max_shift px from guess_uv on an axis. window odd >= 3.
bool RefineMatchLucasKanade(const cv::Mat& ref, const Eigen::Vector2d& ref_uv, const cv::Mat& img,
                            const Eigen::Vector2d& guess_uv, int window, double max_shift,
                            int iterations, Eigen::Vector2d* refined);

}  // namespace internal
}  // namespace vo
