// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// ransac_f's inlier test (Johansson 3.7.2: both point-to-epipolar-line
// distances within t) over all points at once, in structure-of-arrays form so
// that it vectorises (a run-time-chosen AVX2 / AVX-512F build, no fused
// multiply-adds): every build decides each point as the Eigen expression
//   a = (xc, 1), b = (xp, 1), lp = F a, lc = F^T b,
//   |b . lp| <= t |lp_xy| and |b . lp| <= t |lc_xy|
// does, bit for bit (issue 17, session 19; the per-point Eigen form was 3 %
// of best's frame).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace vo {
namespace internal {

/// Current and previous image positions as columns.
struct EpipolarPoints {
  std::vector<double> cu, cv, pu, pv;
  EpipolarPoints(const std::vector<Eigen::Vector2d>& x_curr,
                 const std::vector<Eigen::Vector2d>& x_prev);
  int size() const { return static_cast<int>(cu.size()); }
};

/// out[i] = 1 when point i is an inlier of F at threshold t, else 0; returns
/// the count.
int EpipolarInlierMask(const Eigen::Matrix3d& F, const EpipolarPoints& pts, double t,
                       std::uint8_t* out);

/// The number of inliers when it exceeds `best`; otherwise some number <=
/// best (counting stops once the rest cannot lift it past best).
int EpipolarInlierCountAbove(const Eigen::Matrix3d& F, const EpipolarPoints& pts, double t,
                             int best);

/// The builds this CPU runs, the chosen one first, and the mask with a
/// named one (false: not supported).
std::vector<std::string> EpipolarInlierKernels();
bool EpipolarInlierMaskWithKernel(const std::string& kernel, const Eigen::Matrix3d& F,
                                  const EpipolarPoints& pts, double t, std::uint8_t* out);

}  // namespace internal
}  // namespace vo
