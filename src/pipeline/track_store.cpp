// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "pipeline/track_store.h"

#include <algorithm>

namespace vo {
namespace internal {

void TrackStore::Configure(int capacity) {
  capacity_ = capacity >= 2 ? capacity : 0;
  Clear();
}

void TrackStore::Clear() {
  // The frames' buffers go to the spares (cleared, capacity retained).
  for (std::size_t k = 0; k < frames_.size(); ++k) {
    frames_[k].observations.clear();
    ids_[k].clear();
    spare_frames_.push_back(std::move(frames_[k]));
    spare_ids_.push_back(std::move(ids_[k]));
  }
  frames_.clear();
  ids_.clear();
}

LandmarkObservation TrackStore::Observe(const StereoFeature& f, std::int64_t landmark) {
  LandmarkObservation o;
  o.landmark_id = landmark;
  o.track_id = f.track_id;
  o.left_uv = f.left.uv;
  o.right_uv = f.right.uv;
  o.left_covariance = f.left.covariance;
  o.right_covariance = f.right.covariance;
  return o;
}

WindowFrame& TrackStore::PushFrame(const WindowFrame& header) {
  if (static_cast<int>(frames_.size()) == capacity_) {
    // Rotate: the oldest slot (its buffers) becomes the newest.
    std::rotate(frames_.begin(), frames_.begin() + 1, frames_.end());
    std::rotate(ids_.begin(), ids_.begin() + 1, ids_.end());
    frames_.back().observations.clear();
    ids_.back().clear();
  } else if (!spare_frames_.empty()) {
    frames_.push_back(std::move(spare_frames_.back()));
    ids_.push_back(std::move(spare_ids_.back()));
    spare_frames_.pop_back();
    spare_ids_.pop_back();
  } else {
    frames_.emplace_back();
    ids_.emplace_back();
  }
  WindowFrame& f = frames_.back();
  f.frame_sequence = header.frame_sequence;
  f.frame_index = header.frame_index;
  f.T_world_cam = header.T_world_cam;
  return f;
}

void TrackStore::AddLinkedFrame(const WindowFrame& prev, const WindowFrame& curr,
                                const std::vector<StereoFeature>& P,
                                const std::vector<StereoFeature>& Q,
                                const std::vector<std::uint8_t>& inlier) {
  if (capacity_ == 0) return;
  if (frames_.empty() || frames_.back().frame_sequence != prev.frame_sequence) {
    Clear();
    PushFrame(prev);
  }
  PushFrame(curr);
  const std::size_t ip = frames_.size() - 2, ic = frames_.size() - 1;
  const std::size_t n = std::min({P.size(), Q.size(), inlier.size()});
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t t = P[i].track_id;
    if (!inlier[i] || t < 0 || ids_[ic].count(t) != 0) continue;
    auto it = ids_[ip].find(t);
    if (it == ids_[ip].end()) {
      // The track's first inlier link: it starts in the previous frame.
      it = ids_[ip].emplace(t, next_landmark_++).first;
      frames_[ip].observations.push_back(Observe(P[i], it->second));
    }
    // The current feature carries the previous one's track_id on (front end
    // Commit), so next frame's P finds the landmark under t.
    ids_[ic].emplace(t, it->second);
    frames_[ic].observations.push_back(Observe(Q[i], it->second));
  }
}

void TrackStore::SetPoses(const std::vector<Eigen::Isometry3d>& T_world_cam) {
  for (std::size_t k = 0; k < frames_.size() && k < T_world_cam.size(); ++k) {
    frames_[k].T_world_cam = T_world_cam[k];
  }
}

std::size_t TrackStore::num_observations() const {
  std::size_t n = 0;
  for (const WindowFrame& f : frames_) n += f.observations.size();
  return n;
}

std::size_t TrackStore::reserved_bytes() const {
  std::size_t bytes = (frames_.capacity() + spare_frames_.capacity()) * sizeof(WindowFrame);
  auto add = [&bytes](const std::vector<WindowFrame>& frames,
                      const std::vector<std::unordered_map<std::int64_t, std::int64_t>>& ids) {
    for (const WindowFrame& f : frames) {
      bytes += f.observations.capacity() * sizeof(LandmarkObservation);
    }
    for (const auto& m : ids) {
      bytes += m.bucket_count() * sizeof(void*) +
               m.size() * (2 * sizeof(std::int64_t) + sizeof(void*));
    }
  };
  add(frames_, ids_);
  add(spare_frames_, spare_ids_);
  return bytes;
}

}  // namespace internal
}  // namespace vo
