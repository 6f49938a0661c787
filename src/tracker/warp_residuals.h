// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The residuals of one trial step of the homography tracker's LM
// (predicted_correlation.cpp, Doc 6.5 p.22 "mrq minimize"): for each patch
// pixel x, r = alpha I(u_ref + (A x + t) / (1 + g . x)) + beta - T(x), I the
// current image sampled bilinearly (tracker/bilinear.h's Bilinear). Issue 17,
// session 20: most LM trials are rejected and only their cost is needed, so
// this evaluation, without the gradient, was the larger half of jpl's
// tracker; a build chosen at run time (AVX-512F where the CPU has it, 8 pixels
// at a time, no fused multiply-add) gives the portable build's bits.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace vo {
namespace internal {

/// The patch and the warp of one trial. xs_x, xs_y: the pixels' offsets from
/// the patch centre; templ: their template values; th: the 10 warp parameters
/// (A row-major, t, g, alpha, beta) at the level of `image` (CV_8UC1).
struct WarpTrial {
  const cv::Mat* image = nullptr;
  const double* xs_x = nullptr;
  const double* xs_y = nullptr;
  const double* templ = nullptr;
  int n = 0;
  double uref_x = 0.0, uref_y = 0.0;
  const double* th = nullptr;
};

/// res[i] for i < n as above, each pixel's arithmetic that of
/// predicted_correlation's Evaluate. False (res then unspecified) when some
/// denominator 1 + g . x is not above 0.1 or some sample leaves
/// [0, cols - 1] x [0, rows - 1]: Evaluate's tests.
bool WarpResiduals(const WarpTrial& trial, double* res);

/// The Jacobian row's length: the 10 warp parameters.
constexpr int kWarpParams = 10;

/// WarpResiduals with, per pixel, the sampled value warped[i] and the LM's
/// Jacobian row rows[10 i .. 10 i + 9] (d r / d th, the gradient from
/// tracker/bilinear.h's SampleWithGradient), as Evaluate forms them; false as
/// WarpResiduals, or when a sample's gradient would leave the image.
bool WarpJacobian(const WarpTrial& trial, double* res, double* warped, double* rows);

/// WarpJacobian with the named build (tests); false also for an unknown name.
bool WarpJacobianWithKernel(const std::string& kernel, const WarpTrial& trial, double* res,
                            double* warped, double* rows);

/// Every build this CPU runs, the run-time choice first ("portable" last);
/// WarpResiduals and WarpJacobian have the same builds.
std::vector<std::string> WarpResidualKernels();

/// WarpResiduals with the named build (tests); false also for an unknown name.
bool WarpResidualsWithKernel(const std::string& kernel, const WarpTrial& trial, double* res);

}  // namespace internal
}  // namespace vo
