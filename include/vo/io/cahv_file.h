// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The .cahv / .cahvor / .cahvore text format, as JPL's cmod, mrcal and Vision
// Workbench write it (docs/cahv.md): one `Key = values` line per entry,
//
//   Dimensions = 1024 1024        (width height; optional: Vision Workbench omits it)
//   C = x y z   A = ...   H = ...   V = ...        (required)
//   O = ...   R = r0 r1 r2                          (CAHVOR, CAHVORE)
//   E = e0 e1 e2                                    (CAHVORE)
//   T = 1|2|3   P = L                               (CAHVORE linearity, Vision Workbench:
//                                                   1 perspective L = 1, 2 fisheye L = 0,
//                                                   3 general L = P)
//   Model = CAHVORE3,0.34 = general                 (CAHVORE linearity, mrcal; used
//                                                   when T is absent)
//
// The kind comes from the keys present: E -> CAHVORE (needs O, R and a
// linearity), R -> CAHVOR (needs O), else CAHV. Blank lines and lines starting
// with '#' are skipped; every other key (S, Hs, Hc, Vs, Vc, Theta, "S internal",
// VALID_INTRINSICS_REGION...) is ignored, and an ignored key with an empty
// value ("S =") may be followed by lines of numbers (cmod's covariance
// blocks), which are skipped too. Strict: a known key twice, a wrong count of
// numbers, a non-number, a line that is neither, a missing key, or a model
// that fails Validate() is an error "<name>:<line>: <what>".
#pragma once

#include <string>

#include "vo/camera/cahv.h"
#include "vo/status.h"

namespace vo {

/// Parses the contents of a CAHV-family file; `name` starts every message.
StatusOr<CahvFamilyModel> ParseCahvModel(const std::string& text, const std::string& name);
/// Reads and parses a file (NotFound when it cannot be opened).
StatusOr<CahvFamilyModel> ReadCahvModelFile(const std::string& path);
/// Writes `model` (%.17g, readable by ReadCahvModelFile, mrcal and Vision
/// Workbench: Dimensions first when known, CAHVORE with both T/P and Model).
Status WriteCahvModelFile(const std::string& path, const CahvFamilyModel& model);

}  // namespace vo
