// vo-bench-libs: vo_objects
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The per-frame cost of the zero-translation decision (pipeline
// stationary_gate, src/pipeline/stationary_test.h) on a KITTI-like frame:
// 200 inliers, a moving frame (1 m forward, 0.5 deg yaw) and a still one.
#include <benchmark/benchmark.h>

#include "../tests/support/stereo_pair.h"
#include "pipeline/stationary_test.h"
#include "vo/geometry/so3.h"

namespace {

struct Frame {
  vo::testing::StereoPair pair;
  Eigen::Isometry3d fitted = Eigen::Isometry3d::Identity();
};

Frame MakeFrame(const Eigen::Isometry3d& T_prev_curr) {
  return {vo::testing::MakeStereoPair(T_prev_curr, 0.3, 200, 5), T_prev_curr};
}

void Run(benchmark::State& state, const Frame& f) {
  const vo::StereoCamera cam = vo::testing::Kitti06Camera();
  const vo::testing::StereoPair& p = f.pair;
  for (auto _ : state) {
    const auto v = vo::internal::TestStationary(p.P, p.Q, p.inlier, p.P.size(), cam, f.fitted, 40.0);
    benchmark::DoNotOptimize(v.lambda);
  }
}

void BM_StationaryTestMoving(benchmark::State& state) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = vo::ExpSO3(Eigen::Vector3d(0, 0.5 * M_PI / 180.0, 0));
  T.translation() = Eigen::Vector3d(0.01, 0.0, 1.0);
  static const Frame f = MakeFrame(T);
  Run(state, f);
}
BENCHMARK(BM_StationaryTestMoving)->Unit(benchmark::kMicrosecond);

void BM_StationaryTestStill(benchmark::State& state) {
  static const Frame f = MakeFrame(Eigen::Isometry3d::Identity());
  Run(state, f);
}
BENCHMARK(BM_StationaryTestStill)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
