// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The pair scores of rigidity test #1 (Doc 6.5 p.24; rigidity.cpp): for two
// features i, j seen in both frames, the squared change of their distance over
// its propagated variance. One pair at a time (PairScore, the pair graph) or a
// row of all pairs (a, b > a) at once (PairScoreRow, vectorised across b with
// a run-time-chosen AVX2 / AVX-512F build, every build the same bits as
// PairScore: issue 17, session 19).
#pragma once

#include <string>
#include <vector>

#include "vo/types.h"

namespace vo {
namespace internal {

/// One point of the pair graph, copied out of its StereoFeature: position and
/// the 6 distinct entries of its (symmetric) 3x3 covariance (xx, xy, xz, yy,
/// yz, zz).
struct PointCov {
  double p[3];
  double c[6];
};

PointCov Pack(const StereoFeature& f);

/// a_ij of Doc 6.5 p.24: squared change in distance over its propagated
/// variance (first-order projection of the 3x3 covariances on the pair
/// directions; trace / 3 for coincident points).
double PairScore(const PointCov& pi, const PointCov& pj, const PointCov& qi, const PointCov& qj);

/// The points of one frame as columns (structure of arrays): v[0..2] the
/// position, v[3..8] the covariance entries of PointCov.
struct PointColumns {
  std::vector<double> v[9];
  explicit PointColumns(const std::vector<PointCov>& pts);
};

/// out[b - a - 1] = PairScore(P[a], P[b], Q[a], Q[b]) for b in [a + 1, n),
/// bit for bit.
void PairScoreRow(const PointColumns& P, const PointColumns& Q, int a, int n, double* out);

/// The builds this CPU runs, the chosen one first ("avx512f", "avx2",
/// "portable"), and PairScoreRow with a named one (false: not supported).
std::vector<std::string> PairScoreKernels();
bool PairScoreRowWithKernel(const std::string& kernel, const PointColumns& P,
                            const PointColumns& Q, int a, int n, double* out);

}  // namespace internal
}  // namespace vo
