// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The closest approach of two rays: the one copy behind the JPL stereo
// correlator's ray intersection (Doc 6.5 p.16-17, pyramid_correlation) and
// Johansson's midpoint triangulation (geometry/triangulation.h
// TriangulateMidpoint). Implemented in src/geometry/triangulation.cpp.
#pragma once

#include <Eigen/Core>

namespace vo {
namespace internal {

/// Closest approach of the rays c1 + s d1 and c2 + t d2 (Doc 6.5 p.17). For
/// parallel rays (the slide's dotp == 0 case, where its code got m2 wrong)
/// s = 0 and t = d2·(c1 − c2) / |d2|², the foot of c1 on ray 2, and parallel
/// is set.
struct RayApproach {
  Eigen::Vector3d p1 = Eigen::Vector3d::Zero();  ///< on ray 1
  Eigen::Vector3d p2 = Eigen::Vector3d::Zero();  ///< on ray 2
  double s = 0.0, t = 0.0;
  bool parallel = false;
};
RayApproach ClosestApproach(const Eigen::Vector3d& c1, const Eigen::Vector3d& d1,
                            const Eigen::Vector3d& c2, const Eigen::Vector3d& d2);

}  // namespace internal
}  // namespace vo
