// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// "none": the default back end. Refines nothing (window_frames() = 0, so the
// pipeline keeps no track store and never calls it): the frame-to-frame
// odometry of the faithful presets.
#pragma once

#include <memory>

#include "vo/refiner.h"
#include "vo/status.h"

namespace vo {

/// No options; the struct exists so that `refiner: { name: none, options: {} }`
/// is read like every other stage (unknown keys are errors).
struct NoRefinerOptions {
  template <class V>
  void ForEachField(V& v) {
    (void)v;
  }
  Status Validate() const { return OkStatus(); }
};

/// Registry name "none".
StatusOr<std::unique_ptr<Refiner>> MakeNoRefiner(const NoRefinerOptions& options = {});

}  // namespace vo
