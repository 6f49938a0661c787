// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Per-frame time of the pipeline presets (configs/jpl.yaml, johansson.yaml,
// best.yaml) on real KITTI frames, single thread, and with `threads: 2`.
//
// Data: kitti-06-000-050 from $VO_DATA_DIR, else VO_SOURCE_DIR/../shared/data.
// If it is missing, synthetic frames of vo::sim::MakeScenario("drive") are
// rendered instead and the benchmark label says so.
//
// One benchmark per preset. An iteration = Reset() + the whole sequence; the
// first frame (detection only, no motion) is processed with the timer paused,
// so items = frames with a motion estimate and items_per_second = fps, the
// same frames vo_run averages its "ms/frame" over. Counters: ms_per_frame
// (wall clock, from the timer), outside_us_per_call (the part of a Process()
// call that MotionResult::total_ms does not cover), and the mean ms per frame
// of every stage from
// MotionResult::stages ("detector.fast_grid", "motion_solver.ml", ...; a stage
// called twice per frame, like the JPL stereo re-match, is summed).
//
// With a tiny --benchmark_min_time (the ctest smoke run uses 0.01) only 5
// frames are loaded and each benchmark runs one iteration, so the smoke test
// takes a few seconds.
//
//   flock /tmp/vo-build.lock build/benchmarks/pipeline_benchmark --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vo/io/kitti.h"
#include "vo/pipeline.h"
#include "vo/sim/world.h"

namespace {

struct Frames {
  std::vector<vo::StereoFrame> frames;
  vo::StereoCamera camera;
  std::string label;
  std::string error;
};

int g_max_frames = 51;   // reduced to 5 for the smoke run (see main)
bool g_smoke = false;

std::string DataDir() {
  const char* env = std::getenv("VO_DATA_DIR");
  if (env != nullptr && *env != '\0') return env;
  return std::string(VO_SOURCE_DIR) + "/../shared/data";
}

const Frames& LoadFrames() {
  static const Frames* cached = [] {
    auto* f = new Frames;
    const std::string dir = DataDir() + "/kitti-06-000-050";
    vo::KittiOptions ko;
    ko.last = g_max_frames - 1;
    auto seq = vo::KittiSequence::Open(dir, ko);
    if (seq.ok()) {
      f->camera = seq->camera();
      for (int i = 0; i < seq->size(); ++i) {
        auto frame = seq->Read(i);
        if (!frame.ok()) {
          f->error = dir + ": frame " + std::to_string(i) + ": " + frame.status().message();
          return f;
        }
        f->frames.push_back(*frame);
      }
      f->label = "kitti-06-000-050, " + std::to_string(f->frames.size()) + " frames";
      return f;
    }
    // No KITTI data: synthetic KITTI-like street (exact calibration).
    const int n = g_smoke ? 5 : 20;
    auto sc = vo::sim::MakeScenario("drive", n, 1);
    if (!sc.ok()) {
      f->error = "synthetic drive: " + sc.status().message();
      return f;
    }
    f->camera = sc->camera;
    for (int i = 0; i < static_cast<int>(sc->T_world_cam.size()); ++i) {
      vo::StereoFrame frame;
      vo::Status st = vo::sim::RenderStereo(*sc->world, sc->camera, sc->T_world_cam[i],
                                            vo::sim::RenderOptions(),
                                            1000003ull + static_cast<std::uint64_t>(i), &frame);
      if (!st.ok()) {
        f->error = "synthetic drive: " + st.message();
        return f;
      }
      frame.index = i;
      frame.timestamp = sc->frame_interval_s * i;
      f->frames.push_back(frame);
    }
    f->label = "SYNTHETIC drive (no " + dir + "), " + std::to_string(f->frames.size()) +
               " frames";
    return f;
  }();
  return *cached;
}

void BM_Pipeline(benchmark::State& state, const std::string& preset, int threads) {
  cv::setNumThreads(1);
  const Frames& data = LoadFrames();
  if (!data.error.empty()) {
    state.SkipWithError(data.error.c_str());
    return;
  }
  if (data.frames.size() < 2) {
    state.SkipWithError("need at least 2 frames");
    return;
  }
  const std::string path = std::string(VO_SOURCE_DIR) + "/configs/" + preset + ".yaml";
  auto root = vo::ConfigNode::LoadFile(path);
  if (!root.ok()) {
    state.SkipWithError(root.status().message().c_str());
    return;
  }
  vo::PipelineBuilder builder;
  vo::Status st = builder.FromConfig(*root);
  if (!st.ok()) {
    state.SkipWithError(st.message().c_str());
    return;
  }
  builder.SetCamera(data.camera);
  builder.SetThreads(threads);
  auto pipeline = builder.Build();
  if (!pipeline.ok()) {
    state.SkipWithError(pipeline.status().message().c_str());
    return;
  }

  std::map<std::string, double> stage_ms;  // summed over timed frames
  std::int64_t timed_frames = 0, failed = 0, inliers = 0;
  double wall_ms = 0.0;  // the timed part of every iteration
  double outside_ms = 0.0;  // Process() wall time not in MotionResult::total_ms
  for (auto _ : state) {
    state.PauseTiming();
    pipeline->Reset();
    auto first = pipeline->Process(data.frames[0]);
    state.ResumeTiming();
    if (!first.ok()) {
      state.SkipWithError(first.status().message().c_str());
      return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 1; i < data.frames.size(); ++i) {
      const auto c0 = std::chrono::steady_clock::now();
      auto r = pipeline->Process(data.frames[i]);
      outside_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0)
                        .count() - (r.ok() ? r->total_ms : 0.0);
      if (!r.ok()) {
        state.SkipWithError(r.status().message().c_str());
        return;
      }
      for (const vo::StageSummary& s : r->stages) stage_ms[s.stage + "." + s.name] += s.ms;
      failed += r->success ? 0 : 1;
      inliers += r->num_inliers;
      ++timed_frames;
      benchmark::DoNotOptimize(r->T_world_curr);
    }
    wall_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                   .count();
  }
  state.SetItemsProcessed(timed_frames);
  state.SetLabel(preset + " on " + data.label);
  const double n = static_cast<double>(std::max<std::int64_t>(timed_frames, 1));
  // Wall-clock ms per frame over the timed frames (steady_clock).
  state.counters["ms_per_frame"] = wall_ms / n;
  // The part of a Process() call outside its own timer (argument checks, the
  // result's return): what benchmarks/python_overhead.py compares its
  // binding against.
  state.counters["outside_us_per_call"] = 1e3 * outside_ms / n;
  for (const auto& [name, ms] : stage_ms) state.counters[name] = ms / n;
  state.counters["failed_frames"] = static_cast<double>(failed) / state.iterations();
  state.counters["inliers_per_frame"] = static_cast<double>(inliers) / n;
}

}  // namespace

int main(int argc, char** argv) {
  // The ctest smoke run passes a tiny --benchmark_min_time: 5 frames, 1 iteration.
  for (int i = 1; i < argc; ++i) {
    const char* k = "--benchmark_min_time=";
    if (std::strncmp(argv[i], k, std::strlen(k)) == 0) {
      g_smoke = std::atof(argv[i] + std::strlen(k)) < 0.1;
    }
  }
  if (g_smoke) g_max_frames = 5;
  // BM_Pipeline/P is one thread (issue 17's figure); BM_Pipeline_threads2/P
  // the same preset with `pipeline: threads: 2` (byte-identical output).
  for (int threads : {1, 2}) {
    for (const char* preset : {"jpl", "johansson", "best"}) {
      const std::string name = (threads > 1 ? "BM_Pipeline_threads" + std::to_string(threads)
                                            : std::string("BM_Pipeline")) + "/" + preset;
      auto* b = benchmark::RegisterBenchmark(
          name.c_str(), [p = std::string(preset), threads](benchmark::State& s) {
            BM_Pipeline(s, p, threads);
          });
      b->Unit(benchmark::kMillisecond)->UseRealTime();
      if (g_smoke) b->Iterations(1);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
