// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Sub-pixel re-measurement of a descriptor match by patch comparison (issue
// 12: FAST corners sit on the pixel grid of their detection level, 2 px at
// level 1 under blur). Used by brief_stereo (`subpixel`, along the row) and
// brief_temporal (`refine: patch`, in 2-D). Not in the Johansson thesis.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace vo {
namespace internal {

/// The position in `img` whose window x window patch best matches the patch
/// of `ref` centred on `ref_uv`: zero-mean SSD (a brightness offset between
/// the images does not count) over the integer shifts |dx| <= search_x,
/// |dy| <= search_y of `guess_uv`, then a parabola through the minimum and
/// its two neighbours on each searched axis (an axis with search 0 keeps the
/// guess). Patches are sampled bilinearly (cv::getRectSubPix: replicated
/// border, no read outside the images). False, and *refined untouched, when
/// the minimum lies on the edge of a searched axis (the match and the patch
/// disagree by more than the search) or a parabola is flat. window odd >= 3.
bool RefineByPatchSsd(const cv::Mat& ref, const Eigen::Vector2d& ref_uv, const cv::Mat& img,
                      const Eigen::Vector2d& guess_uv, int window, int search_x, int search_y,
                      Eigen::Vector2d* refined);

}  // namespace internal
}  // namespace vo
