// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// brief_stereo's box search (Johansson 3.7.1: |dy| <= max_dy, disparity in
// [d_min, d_max]) over features kept in 4-px bands of rows, each band sorted
// by column: the positions of the features inside one query's box, in band
// order and within a band in column order. The portable build finds each
// band's first column that can pass (disparity range widened by 1 px) by
// counting and walks to the last; the AVX-512
// build (issue 17, session 21) tests every feature of the band with the same
// comparisons, 8 at a time, and compress-stores the ones inside: the box test
// decides alone (a feature outside that column range fails it), so both give the
// same list for finite columns and rows.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vo {
namespace internal {

/// Features in band order: band b's positions are [start[b], start[b + 1]);
/// position k has column u[k], row v[k] and descriptor row rows[k].
struct BandedFeatures {
  const double* u = nullptr;
  const double* v = nullptr;
  const std::uint8_t* const* rows = nullptr;
  const int* start = nullptr;
  bool all_finite = false;  ///< every u and v finite (else the portable build runs)
};

/// One query: the point (x, y) in the other image; left_side: (x, y) is in
/// the left image (disparity x - u), else in the right (u - x). Bands
/// [b0, b1] cover rows y +- max_dy.
struct BoxQuery {
  double x = 0.0, y = 0.0;
  bool left_side = true;
  double d_min = 0.0, d_max = 0.0, max_dy = 0.0;
  int b0 = 0, b1 = -1;
};

/// Writes the positions inside the box to pos[0 .. n) and their descriptor
/// rows to cand[0 .. n) (room for start[b1 + 1] - start[b0] each); returns n.
int CollectBoxCandidates(const BandedFeatures& f, const BoxQuery& q, int* pos,
                         const std::uint8_t** cand);

/// Every build this CPU runs, the run-time choice first ("portable" last).
std::vector<std::string> BoxCandidateKernels();

/// CollectBoxCandidates with the named build (tests); -1 for an unknown name.
int CollectBoxCandidatesWithKernel(const std::string& kernel, const BandedFeatures& f,
                                   const BoxQuery& q, int* pos, const std::uint8_t** cand);

}  // namespace internal
}  // namespace vo
