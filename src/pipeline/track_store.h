// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The landmark track store of the back end (issue 13): the last `capacity`
// frames, each with its pose and the stereo observations (pixels and their
// 2x2 covariances) of the landmarks it shares with its neighbours. It
// generalises the two-frame model refinement (Doc 6.5 p.30-31, which fuses a
// durable landmark per track from one frame into the next) to a window.
//
// Identity: a landmark continues from frame to frame through an INLIER
// correspondence (after every rejector) between the front end's features:
// the previous feature's track_id finds the landmark in the previous frame,
// and the current feature, which carries that track_id on, joins it. A track
// the rejectors cut (an outlier link) restarts as a new landmark, so a
// mismatch never joins two physical points.
//
// Bounded: at most `capacity` frames are held; the oldest frame's buffers
// are reused for the newest (no allocation once the window is full and the
// feature count stable), so memory stays flat over any sequence length.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "vo/refiner.h"
#include "vo/types.h"

namespace vo {
namespace internal {

class TrackStore {
 public:
  /// Frames held, >= 2 (0 = the store is off: every call is a no-op).
  void Configure(int capacity);
  int capacity() const { return capacity_; }
  /// Forgets every frame (after a failed frame, Reset).
  void Clear();
  /// Adds frame `curr` linked to frame `prev` by the correspondences
  /// P[i] (prev) <-> Q[i] (curr) with inlier[i] != 0. When the newest stored
  /// frame is not `prev` (empty store, or a break), the window restarts at
  /// `prev`. Evicts the oldest frame when full.
  void AddLinkedFrame(const WindowFrame& prev, const WindowFrame& curr,
                      const std::vector<StereoFeature>& P, const std::vector<StereoFeature>& Q,
                      const std::vector<std::uint8_t>& inlier);
  /// Oldest first; the newest last.
  const std::vector<WindowFrame>& frames() const { return frames_; }
  /// Replaces the poses (a refiner's output, same order as frames()).
  void SetPoses(const std::vector<Eigen::Isometry3d>& T_world_cam);
  /// Observations held over all frames.
  std::size_t num_observations() const;
  /// Bytes reserved by the frames' buffers (observations and id maps): what
  /// must stay flat over a long run.
  std::size_t reserved_bytes() const;

 private:
  // The newest frame slot (reusing the oldest's buffers when full).
  WindowFrame& PushFrame(const WindowFrame& header);
  static LandmarkObservation Observe(const StereoFeature& f, std::int64_t landmark);

  int capacity_ = 0;
  std::vector<WindowFrame> frames_;
  // Per frame (parallel to frames_): the front end's track_id -> landmark id.
  std::vector<std::unordered_map<std::int64_t, std::int64_t>> ids_;
  // Buffers of cleared frames, reused before any new allocation.
  std::vector<WindowFrame> spare_frames_;
  std::vector<std::unordered_map<std::int64_t, std::int64_t>> spare_ids_;
  std::int64_t next_landmark_ = 0;
};

}  // namespace internal
}  // namespace vo
