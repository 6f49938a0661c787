// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "pipeline/blur_floor.h"

#include <algorithm>

namespace vo {
namespace internal {
namespace {

constexpr double kMinRatio = 2.0;   // clean sequences stay below 1.5 (header)
constexpr double kMaxRatio = 20.0;  // a frame with no gradient left

// The larger of a / b and b / a; kMaxRatio when exactly one is zero, 1 when both are.
double SharpnessRatio(double a, double b) {
  if (!(a > 0.0) && !(b > 0.0)) return 1.0;
  if (!(a > 0.0) || !(b > 0.0)) return kMaxRatio;
  return std::min(kMaxRatio, std::max(a / b, b / a));
}

double AxisFloor(double prev, double curr, double gain) {
  const double r = SharpnessRatio(prev, curr);
  return r < kMinRatio ? 0.0 : gain * (r - 1.0);
}

}  // namespace

Eigen::Vector2d BlurFloorSigma(const AxisSharpness& prev, const AxisSharpness& curr, double gain) {
  if (!(gain > 0.0)) return Eigen::Vector2d::Zero();
  return {AxisFloor(prev.x, curr.x, gain), AxisFloor(prev.y, curr.y, gain)};
}

}  // namespace internal
}  // namespace vo
