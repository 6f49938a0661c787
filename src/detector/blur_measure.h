// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// How blurred an image pyramid is, with the pixel noise taken out (issue 12:
// "acquisition under blur"). fast_grid's detect_level "auto" uses it to pick
// the finest pyramid level whose image is not oversampled.
//
// For a sharp image the mean squared first difference E_L of pyramid level L
// (cv::pyrDown, 5-tap binomial) is about the same at L and L+1 (ratio of the
// root ~1); for an image blurred by a Gaussian of sigma >> 1 px, halving the
// resolution doubles every gradient (ratio -> 2). Pixel noise adds to E_L
// a term the blur does not change, which hides the blur at level 0: 4 DN of
// noise on a 3 px blurred KITTI frame turns the ratio from 1.90 into 1.05.
// So the noise sigma is estimated at level 0 (Immerkaer 1996, "Fast noise
// variance estimation", CVIU 64(2): the mean absolute response to the
// 3x3 mask [1 -2 1; -2 4 -2; 1 -2 1], times sqrt(pi/2) / 6), its share of
// E_L is computed exactly from the pyramid's filter (NoiseDifferenceGain), and
// removed: S_L = max(E_L - v_L, 0). The measure is q_L = sqrt(S_{L+1} / S_L).
//
// Figures (kitti-06 frames, every 3rd of 51, scripts in docs/results.md
// "Session 6"): q_0 0.95-1.08 sharp, 0.97-1.09 with 4 DN noise, 1.59-1.73 at
// 1.5 px blur (with or without 4 DN), 1.74-1.93 at 3 px blur + 4 DN.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace vo {
namespace internal {

/// Immerkaer's noise sigma of an 8-bit image, in grey levels, from every 4th
/// row triple (0 for images smaller than 3x3).
double EstimateNoiseSigma(const cv::Mat& gray8);

/// Mean squared first difference (x and y) of an 8-bit image over every 4th
/// row, in grey levels squared (0 for images smaller than 2x2).
double MeanSquaredDifference(const cv::Mat& gray8);

/// The variance of a first difference at pyramid level `level` of white noise
/// of unit variance at level 0, through `level` cv::pyrDown steps (exact for
/// the 5-tap binomial filter away from the border): 2 at level 0, 0.0897 at
/// level 1, 0.0161 at 2, 0.00373 at 3.
double NoiseDifferenceGain(int level);

/// Noise-corrected gradient energies S_L for every level of `pyramid`
/// (level 0 first), with the level-0 noise sigma estimated from pyramid[0];
/// each level's uint8 rounding (1/12 grey level^2 per pixel) is removed too.
std::vector<double> SignalGradientEnergy(const std::vector<cv::Mat>& pyramid);

/// q_L = sqrt(S_{L+1} / S_L) for L = 0 .. pyramid.size() - 2; a level with no
/// signal left (S_L == 0) reports 2 (the value of a fully oversampled image).
std::vector<double> BlurRatios(const std::vector<cv::Mat>& pyramid);

/// Per-axis sharpness of an 8-bit image for comparing two frames of one
/// sequence (pipeline blur_floor, issue 16): the mean squared first
/// difference along x and along y over every 4th row pair, each with the
/// noise's share (2 sigma^2, sigma from EstimateNoiseSigma) removed, divided
/// by the image's noise-corrected grey-level variance so that a gain change
/// cancels. Both 0 when the image has no variance left (or is smaller than
/// 3x3).
struct AxisSharpness {
  double x = 0.0;
  double y = 0.0;
};
AxisSharpness MeasureAxisSharpness(const cv::Mat& gray8);

}  // namespace internal
}  // namespace vo
