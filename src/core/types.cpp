// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/types.h"

namespace vo {

const char* PredictionSourceName(PredictionSource source) {
  switch (source) {
    case PredictionSource::kPrior:
      return "prior";
    case PredictionSource::kConstantVelocity:
      return "constant_velocity";
    case PredictionSource::kImageMotion:
      return "image_motion";
    case PredictionSource::kZeroMotion:
      return "zero_motion";
  }
  return "unknown";
}

}  // namespace vo
