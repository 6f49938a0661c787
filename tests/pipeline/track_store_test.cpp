// vo-test-libs: vo_objects
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The back end's track store (src/pipeline/track_store.h): landmark identity
// through inlier links only, a window of at most `capacity` frames, and
// memory that stays flat over 1000 frames.
#include "pipeline/track_store.h"

#include <gtest/gtest.h>

namespace vo {
namespace internal {
namespace {

StereoFeature Feature(std::int64_t track_id, double u) {
  StereoFeature f;
  f.track_id = track_id;
  f.left.track_id = track_id;
  f.left.uv = Eigen::Vector2d(u, 100.0);
  f.right.uv = Eigen::Vector2d(u - 10.0, 100.0);
  return f;
}

WindowFrame Header(std::int64_t seq) {
  WindowFrame f;
  f.frame_sequence = seq;
  f.frame_index = seq;
  return f;
}

// Frame seq linked to seq - 1 by features with ids [first, first + n); the
// ids continue (a feature keeps its previous track_id).
void Link(TrackStore* store, std::int64_t seq, std::int64_t first, int n,
          std::vector<std::uint8_t> inlier = {}) {
  std::vector<StereoFeature> P, Q;
  for (int i = 0; i < n; ++i) {
    P.push_back(Feature(first + i, 10.0 + i));
    Q.push_back(Feature(first + i, 12.0 + i));
  }
  if (inlier.empty()) inlier.assign(static_cast<std::size_t>(n), 1);
  store->AddLinkedFrame(Header(seq - 1), Header(seq), P, Q, inlier);
}

TEST(TrackStore, LandmarksContinueThroughInlierLinksOnly) {
  TrackStore store;
  store.Configure(5);
  Link(&store, 1, 0, 3);
  Link(&store, 2, 0, 3, {1, 0, 1});  // track 1's link is an outlier
  Link(&store, 3, 0, 3);
  const std::vector<WindowFrame>& f = store.frames();
  ASSERT_EQ(f.size(), 4u);
  auto landmark = [&](std::size_t k, std::int64_t track) -> std::int64_t {
    for (const LandmarkObservation& o : f[k].observations) {
      if (o.track_id == track) return o.landmark_id;
    }
    return -1;
  };
  EXPECT_EQ(landmark(0, 0), landmark(3, 0)) << "track 0 is one landmark over 4 frames";
  // Track 1: frames 0-1 are one landmark; the outlier link 1 -> 2 cuts it;
  // the inlier link 2 -> 3 starts a new landmark in frame 2.
  EXPECT_NE(landmark(1, 1), -1);
  EXPECT_EQ(landmark(0, 1), landmark(1, 1));
  EXPECT_NE(landmark(2, 1), -1);
  EXPECT_EQ(landmark(2, 1), landmark(3, 1));
  EXPECT_NE(landmark(1, 1), landmark(2, 1)) << "a cut track restarts as a new landmark";
}

TEST(TrackStore, ABrokenChainRestartsTheWindow) {
  TrackStore store;
  store.Configure(5);
  Link(&store, 1, 0, 3);
  Link(&store, 2, 0, 3);
  Link(&store, 7, 100, 3);  // frame 6 is not the newest stored frame
  ASSERT_EQ(store.frames().size(), 2u);
  EXPECT_EQ(store.frames().front().frame_sequence, 6);
}

TEST(TrackStore, HoldsAtMostCapacityFramesAndMemoryStaysFlatOver1000Frames) {
  TrackStore store;
  store.Configure(10);
  std::size_t bytes_at_100 = 0;
  for (int seq = 1; seq <= 1000; ++seq) {
    // 300 features per frame; a third of the tracks end and new ones begin.
    Link(&store, seq, seq * 100, 300);
    ASSERT_LE(store.frames().size(), 10u);
    ASSERT_LE(store.num_observations(), 10u * 600u);
    if (seq == 100) bytes_at_100 = store.reserved_bytes();
  }
  EXPECT_EQ(store.frames().size(), 10u);
  EXPECT_EQ(store.frames().back().frame_sequence, 1000);
  EXPECT_LE(store.reserved_bytes(), bytes_at_100 + bytes_at_100 / 10)
      << "memory grew from " << bytes_at_100 << " to " << store.reserved_bytes() << " bytes";
  store.Clear();
  EXPECT_EQ(store.num_observations(), 0u);
}

TEST(TrackStore, CapacityZeroKeepsNothing) {
  TrackStore store;
  store.Configure(0);
  Link(&store, 1, 0, 3);
  EXPECT_TRUE(store.frames().empty());
}

}  // namespace
}  // namespace internal
}  // namespace vo
