// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Descriptor stereo matching (Johansson 3.6, 3.7): every left feature is
// compared by BRIEF Hamming distance with the right features inside a box
// (|dv| <= max_dy, disparity in [fx b / max_depth, fx b / min_depth]); the best
// one must pass a distance threshold, a ratio (uniqueness) test and optionally
// a left-right consistency check; then the epipolar verification with the
// calibrated F_l/r = StereoCamera::FundamentalLeftRight() (3.7.2), Kanatani's
// optimal correction (3.8.1) and SVD triangulation (3.8.2).
//
// OUTPUT. StereoFeature::left / right keep the MEASURED pixel positions of the
// detector (covariance pixel_sigma^2 I); p_cam is triangulated from the
// optimally corrected positions. StereoFeature::covariance (m^2):
// * covariance = "jacobian" (default): first-order propagation of independent
//   pixel noise pixel_sigma on (u_l, v_l, u_r, v_r) through the rectified
//   triangulation (RectifiedTriangulationCovariance);
// * covariance = "expected_error": diagonal diag(s_lat^2, s_lat^2, s_z^2) with
//   s_lat = pixel_sigma Z / fx and s_z = max(eps_4.2, pixel_sigma sqrt(2) Z^2/(fx b)),
//   i.e. Johansson's eq. 4.2 expected error floored by the pixel-noise depth
//   error (eq. 4.2 alone is zero for a match that needed no correction).
// Either way the eq. 4.2 value of every output is available through
// BriefStereoMatcher::last_geometric_errors().
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vo/config.h"
#include "vo/stereo_matcher.h"

namespace vo {

struct BriefStereoOptions {
  double max_dy = 15.0;            ///< px, |v_l - v_r| box half height (Johansson 3.7.1), [0, 200]
  double min_depth = 1.0;          ///< m, nearest accepted depth (-> max disparity), > 0
  double max_depth = 100.0;        ///< m, farthest accepted depth (-> min disparity), > min_depth
  int max_distance = 64;           ///< Hamming bits (of 256) for the best match, [0, 256]
  double ratio = 0.9;              ///< best <= ratio * second best; 1 disables, (0, 1]
  bool left_right_check = true;    ///< the right feature's best left match must be this one
  double epipolar_threshold = 2.0; ///< px, max distance of x_r to the line F x_l, > 0
  double pixel_sigma = 0.5;        ///< px, feature position standard deviation, > 0
  std::string covariance = "jacobian";  ///< "jacobian" | "expected_error"
  int correction_iterations = 10;  ///< Kanatani iterations cap, [1, 100]
  /// How the corrected pair is triangulated (3.8.2): "svd", the thesis'
  /// homogeneous DLT (TriangulateDLT), or "inhomogeneous", the same rows
  /// solved with w = 1 (TriangulateDLTInhomogeneous): the same point for a
  /// corrected pair (relative difference <= 1e-10 measured), ~15x cheaper.
  std::string triangulation = "svd";
  /// Sub-pixel disparity (not in the thesis; an improvement): FAST corners
  /// sit on the pixel grid of their detection level, so a descriptor match
  /// knows the disparity to +-1 px at level 0 and +-2 px at level 1
  /// (fast_grid detect_level). "patch": the right position is re-measured
  /// against the left by zero-mean SSD of a subpixel_window^2 patch at the
  /// left's row, over integer shifts of +-subpixel_search px around the
  /// matched right corner, plus a parabola through the minimum and its two
  /// neighbours (src/correlation/patch_refine.h); a minimum on the edge of the
  /// search is rejected (rejected_subpixel: the descriptor and the patch
  /// disagree). The refined right position (u_r', v_l) is the output's
  /// measured right position. "auto": "patch" when the left features were
  /// detected above level 0 (FeatureSet::level, i.e. a blurred image), else
  /// "none" (the thesis). Measured in docs/results.md "Session 6". "lk":
  /// Lucas-Kanade from the matched corner instead of the SSD search
  /// (src/correlation/lucas_kanade.h; the row stays the left's; dropped when
  /// it fails or moves more than subpixel_search px), as brief_temporal's
  /// `refine: lk`.
  std::string subpixel = "none";
  int subpixel_window = 15;        ///< px, odd, [3, 41]
  int subpixel_search = 5;         ///< px, [1, 16]

  template <class V>
  void ForEachField(V& v) {
    v("max_dy", max_dy);
    v("min_depth", min_depth);
    v("max_depth", max_depth);
    v("max_distance", max_distance);
    v("ratio", ratio);
    v("left_right_check", left_right_check);
    v("epipolar_threshold", epipolar_threshold);
    v("pixel_sigma", pixel_sigma);
    v("covariance", covariance);
    v("correction_iterations", correction_iterations);
    v("triangulation", triangulation);
    v("subpixel", subpixel);
    v("subpixel_window", subpixel_window);
    v("subpixel_search", subpixel_search);
  }
  Status Validate() const {
    VO_VALIDATE(max_dy >= 0.0 && max_dy <= 200.0, "max_dy", max_dy);
    VO_VALIDATE(min_depth > 0.0, "min_depth", min_depth);
    VO_VALIDATE(max_depth > min_depth, "max_depth", max_depth);
    VO_VALIDATE(max_distance >= 0 && max_distance <= 256, "max_distance", max_distance);
    VO_VALIDATE(ratio > 0.0 && ratio <= 1.0, "ratio", ratio);
    VO_VALIDATE(epipolar_threshold > 0.0, "epipolar_threshold", epipolar_threshold);
    VO_VALIDATE(pixel_sigma > 0.0, "pixel_sigma", pixel_sigma);
    VO_VALIDATE(covariance == "jacobian" || covariance == "expected_error", "covariance",
                covariance);
    VO_VALIDATE(correction_iterations >= 1 && correction_iterations <= 100,
                "correction_iterations", correction_iterations);
    VO_VALIDATE(triangulation == "svd" || triangulation == "inhomogeneous", "triangulation",
                triangulation);
    VO_VALIDATE(subpixel == "none" || subpixel == "patch" || subpixel == "auto" || subpixel == "lk",
                "subpixel", subpixel);
    VO_VALIDATE(subpixel_window >= 3 && subpixel_window <= 41 && subpixel_window % 2 == 1,
                "subpixel_window", subpixel_window);
    VO_VALIDATE(subpixel_search >= 1 && subpixel_search <= 16, "subpixel_search",
                subpixel_search);
    return OkStatus();
  }
};

/// Counts of the last Match() call.
struct BriefStereoStats {
  int left_features = 0;
  int no_candidate = 0;          ///< nothing inside the box
  int rejected_distance = 0;     ///< best Hamming distance > max_distance
  int rejected_ratio = 0;
  int rejected_left_right = 0;
  int rejected_epipolar = 0;
  int rejected_triangulation = 0;  ///< correction failed, point at infinity or Z <= 0
  int rejected_subpixel = 0;     ///< subpixel: the patch minimum on the search's edge
  int accepted = 0;
  double mean_abs_dy = 0.0;      ///< px, mean |v_l - v_r| of accepted (measured)
  double mean_geometric_error = 0.0;  ///< m, mean eq. 4.2 error of accepted
};

/// The "brief_stereo" matcher's own interface, returned by
/// MakeBriefStereoMatcher (one created by name from a config is this type
/// too): a StereoMatcher plus the diagnostics of its last Match().
class BriefStereoMatcher : public StereoMatcher {
 public:
  virtual const BriefStereoStats& last_stats() const = 0;
  /// Eq. 4.2 expected depth error (m) of each output of the last Match(),
  /// parallel to its `out` vector.
  virtual const std::vector<double>& last_geometric_errors() const = 0;
};

/// Creates the "brief_stereo" matcher (Validate() errors are returned).
StatusOr<std::unique_ptr<BriefStereoMatcher>> MakeBriefStereoMatcher(
    const BriefStereoOptions& options = {});

}  // namespace vo
