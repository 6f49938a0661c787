// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// nav_corimg: pseudo-normalised template correlation with a subpixel peak and
// its covariance (Doc 6.5 p.14-15, after JPL's corr_image.c).
//
// Score of a template u1 against the equally sized window u2 of the search image
// at one position (n = template pixels, i = mean-removed values):
//
//   s = 2 Σ(i1 i2) / (Σ i1² + Σ i2²)                                (Doc 6.5 p.14)
//     = 2 (n Σu1u2 − Σu1 Σu2) / (n Σu1² − (Σu1)² + n Σu2² − (Σu2)²)
//
// s is in [-1, 1], 1 only for windows equal up to an offset (not a gain: unlike
// NCC, a contrast change lowers the score). A flat template against a flat
// window (0/0) scores 0. Σu2, Σu2² are running sums marched down swaths and
// along rows (Doc 6.5 p.15); Σu1u2 is the dominant cost and is computed exactly
// in integers with SIMD (SSE2 baseline, AVX2 / AVX-512BW chosen at run time);
// the result does not depend on the instruction set.
//
// Geometry: the search image has (S_rows, S_cols) pixels, the template (t_rows,
// t_cols), both odd; the score surface has (S_rows − t_rows + 1) x
// (S_cols − t_cols + 1) positions, position (x, y) = template top-left pixel at
// search pixel (x, y), i.e. template centre at (x + t_cols/2, y + t_rows/2).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "vo/status.h"

namespace vo {

struct NavCorimgOptions {
  /// Multiplier k0 of the covariance (dimensionless, > 0); 1 = the models as
  /// derived and calibrated in nav_corimg.cpp (tests/correlation/
  /// nav_corimg_test.cpp measures mean NEES/2 per noise level). Raise it to
  /// cover model errors the white-noise model does not see.
  double covariance_scale = 1.0;
  /// Floor of (1 − peak score) in the covariance model (dimensionless, > 0) so a
  /// perfect noise-free match does not claim zero uncertainty.
  double min_residual = 1e-4;

  /// Lucas-Kanade (Gauss-Newton, bicubic) iterations refining the parabola's
  /// offset (Doc 6.5 p.19 "would KL be better?": yes, see nav_corimg.cpp);
  /// 0 = the slide's parabola only. Range [0, 50].
  int refine_iterations = 10;

  template <class V>
  void ForEachField(V& v) {
    v("covariance_scale", covariance_scale);
    v("min_residual", min_residual);
    v("refine_iterations", refine_iterations);
  }
  Status Validate() const;
};

/// Result of one correlation.
struct CorrelationResult {
  bool ok = false;     ///< a well-defined, isolated maximum was found
  std::string reason;  ///< why not, when !ok
  /// Subpixel location of the TEMPLATE CENTRE in search-image pixel coordinates
  /// (vo convention: pixel centres at integers). Valid when ok; when the
  /// subpixel step failed it still holds the best integer location.
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  Eigen::Vector2i best_integer = Eigen::Vector2i::Zero();  ///< position (x, y) of the best score
  double score = 0.0;               ///< quadratic interpolated at the subpixel peak
  double best_integer_score = 0.0;  ///< score at best_integer
  /// Sigma of `offset` in px² (a COVARIANCE, not the inverse), of the RELATIVE
  /// offset (noise in both images). With the Lucas-Kanade refinement (default):
  /// its Gauss-Newton covariance, residual variance x (noise-free gradient
  /// energy)^-1. Without it (refine_iterations = 0, the slide's parabola):
  /// Sigma = 2 k0 · 2 max(1 − s, min_residual) / n · (−H)^-1 with H = [2A C; C 2B]
  /// the Hessian of the fitted quadratic A x² + B y² + C xy + … (Doc 6.5 p.15
  /// calls [2A C; C 2B] "Sigma_L"; it is the curvature, and Sigma_L^-1 in the
  /// slide's sense is our `information`); the extra 2 is measured. Derivations in
  /// nav_corimg.cpp.
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
  Eigen::Matrix2d information = Eigen::Matrix2d::Identity();  ///< covariance^-1, px^-2
};

/// Correlates `templ` (CV_8UC1, odd rows and cols, >= 3x3) over `search`
/// (CV_8UC1, at least 3 pixels larger than the template in each direction so a
/// 3x3 neighbourhood exists). Both may be ROI views. Fills `*result`; writes the
/// score surface (CV_64F, positions as above) into `*surface` when non-null.
/// Non-OK Status only for unusable input (type, empty, sizes); a flat or
/// ambiguous match is result->ok = false with a reason.
Status NavCorimg(const cv::Mat& templ, const cv::Mat& search, CorrelationResult* result,
                 cv::Mat* surface = nullptr, const NavCorimgOptions& options = {});

/// Only the score surface (CV_64F); the benchmarked kernel. Needs search >=
/// template in both directions.
Status NavCorimgSurface(const cv::Mat& templ, const cv::Mat& search, cv::Mat* surface);

/// Subpixel peak, score and covariance from a bare score surface (any CV_64F
/// surface), fitting the quadratic to the scores themselves. NavCorimg() does
/// better: it fits the zero-mean SSD implied by the scores, which removes a bias
/// of up to ~0.1 px (see nav_corimg.cpp); prefer it.
void NavCorimgPeak(const cv::Mat& surface, int template_rows, int template_cols,
                   const NavCorimgOptions& options, CorrelationResult* result);

/// Name of the Σu1u2 kernel chosen at run time ("avx512bw", "avx2", "sse2";
/// "scalar" off x86).
const char* NavCorimgKernelName();

/// Every kernel this CPU can run, the run-time choice first, "scalar" last.
std::vector<std::string> NavCorimgSupportedKernels();

/// NavCorimgSurface() with the named kernel instead of the run-time choice
/// (tests and benchmarks; the result is the same for every kernel). An unknown
/// or unsupported name is an InvalidArgument Status listing the supported ones.
Status NavCorimgSurfaceWithKernel(const std::string& kernel, const cv::Mat& templ,
                                  const cv::Mat& search, cv::Mat* surface);

}  // namespace vo
