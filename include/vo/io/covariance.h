// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Covariance files (issue 16), one line per frame:
//   index c00 c01 ... c05 c10 ... c55
// the frame index and the 36 values (row-major, %.9g) of a 6x6 covariance in
// the convention of types.h (delta = [dtheta (rad); dt (m)], right
// perturbation, rotation block first, Sigma not Sigma^-1).
// * covariance.txt: of each frame's T_prev_curr (frame 0: zeros).
// * covariance_world.txt: of each frame's T_world_curr, propagated along the
//   chain to first order (ComposeCovariance in geometry/so3.h).
// Lines starting with '#' and blank lines are skipped when reading.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vo/status.h"
#include "vo/types.h"

namespace vo {

struct CovarianceFile {
  std::vector<std::int64_t> index;    ///< the first column of each line
  std::vector<Matrix6d> covariance;   ///< parallel to index
};

/// One line (with the trailing '\n').
std::string FormatCovarianceLine(std::int64_t index, const Matrix6d& covariance);

/// Reads a covariance file. Errors name "file:line": not 37 numbers, a
/// non-integer index, a value that is not a number (nan and inf are read:
/// the writer uses them for "unknown"), an index not increasing.
StatusOr<CovarianceFile> ReadCovarianceFile(const std::string& path);

}  // namespace vo
