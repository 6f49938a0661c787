// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Writes a simulated scenario to disk in the KITTI odometry layout
// (image_0/, image_1/ PNG, calib.txt, poses.txt, times.txt), readable by
// vo::KittiSequence.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "vo/config.h"
#include "vo/sim/world.h"
#include "vo/status.h"

namespace vo {
namespace sim {

struct SimulateOptions {
  double drop_probability = 0.0;  ///< each frame but the first is dropped with this probability, [0, 1)
  std::uint64_t seed = 1;         ///< pixel-noise and frame-drop seed
  RenderOptions render;
  template <class V>
  void ForEachField(V& v) {
    v("drop_probability", drop_probability);
    render.ForEachField(v);
  }
  Status Validate() const {
    VO_VALIDATE(drop_probability >= 0 && drop_probability < 1, "drop_probability",
                drop_probability);
    return render.Validate();
  }
};

/// Renders every kept frame of `scenario` into `out_dir` (created if needed).
/// poses.txt holds the ground truth of the written frames, times.txt their
/// times (original index * frame_interval_s, so drops show as gaps).
/// `progress` (may be empty) is called after each written frame with
/// (written, total_kept). Returns the number of frames written.
StatusOr<int> WriteKittiScenario(const Scenario& scenario, const std::string& out_dir,
                                 const SimulateOptions& options = {},
                                 const std::function<void(int, int)>& progress = {});

}  // namespace sim
}  // namespace vo
