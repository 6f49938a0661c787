// vo-bench-libs: vo_core vo_correlation
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// nav_corimg (Doc 6.5 p.14-15) against OpenCV matchTemplate.
//
// Arguments /<t>/<s>: a t x t template and an s x s WINDOW OF POSITIONS, i.e.
// the search image is (s + t − 1)² pixels and every call scores s² positions.
// items_per_second = template positions scored per second. Single thread
// (cv::setNumThreads(1)); all three use the same inputs: a band-limited random
// texture ("natural-ish": Gaussian-blurred noise plus a gradient), with the
// template cut from the middle of the search image.
#include <benchmark/benchmark.h>

#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "vo/correlation/nav_corimg.h"

namespace {

struct Inputs {
  cv::Mat templ, search;
};

Inputs MakeInputs(int t, int s) {
  const int side = s + t - 1;
  cv::RNG rng(12345 + t * 1000 + s);
  cv::Mat noise(side + 8, side + 8, CV_32F);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 60.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.2);
  cv::Mat img(side, side, CV_8UC1);
  for (int y = 0; y < side; ++y) {
    for (int x = 0; x < side; ++x) {
      img.at<std::uint8_t>(y, x) =
          cv::saturate_cast<std::uint8_t>(110.0 + 0.3 * x + noise.at<float>(y + 4, x + 4) * 2.0);
    }
  }
  Inputs in;
  in.search = img;
  const int o = (side - t) / 2;
  in.templ = img(cv::Rect(o, o, t, t)).clone();
  return in;
}

void BM_NavCorimg(benchmark::State& state) {
  cv::setNumThreads(1);
  const int t = static_cast<int>(state.range(0)), s = static_cast<int>(state.range(1));
  const Inputs in = MakeInputs(t, s);
  cv::Mat surface;
  for (auto _ : state) {
    vo::Status st = vo::NavCorimgSurface(in.templ, in.search, &surface);
    benchmark::DoNotOptimize(surface.data);
    if (!st.ok()) state.SkipWithError(st.ToString().c_str());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(s) * s);
  state.SetLabel(vo::NavCorimgKernelName());
}

void BM_NavCorimgWithPeak(benchmark::State& state) {
  cv::setNumThreads(1);
  const int t = static_cast<int>(state.range(0)), s = static_cast<int>(state.range(1));
  const Inputs in = MakeInputs(t, s);
  cv::Mat surface;
  vo::CorrelationResult result;
  for (auto _ : state) {
    vo::Status st = vo::NavCorimg(in.templ, in.search, &result, &surface);
    benchmark::DoNotOptimize(result.offset.data());
    if (!st.ok()) state.SkipWithError(st.ToString().c_str());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(s) * s);
}

// Each kernel the CPU supports, forced (the run-time choice is the widest).
void BM_NavCorimgKernel(benchmark::State& state, const std::string& kernel) {
  cv::setNumThreads(1);
  const int t = static_cast<int>(state.range(0)), s = static_cast<int>(state.range(1));
  const Inputs in = MakeInputs(t, s);
  cv::Mat surface;
  for (auto _ : state) {
    vo::Status st = vo::NavCorimgSurfaceWithKernel(kernel, in.templ, in.search, &surface);
    benchmark::DoNotOptimize(surface.data);
    if (!st.ok()) state.SkipWithError(st.ToString().c_str());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(s) * s);
}

void MatchTemplateBench(benchmark::State& state, int method) {
  cv::setNumThreads(1);
  const int t = static_cast<int>(state.range(0)), s = static_cast<int>(state.range(1));
  const Inputs in = MakeInputs(t, s);
  cv::Mat result;
  for (auto _ : state) {
    cv::matchTemplate(in.search, in.templ, result, method);
    benchmark::DoNotOptimize(result.data);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(s) * s);
}

void BM_MatchTemplateCcorrNormed(benchmark::State& state) {
  MatchTemplateBench(state, cv::TM_CCORR_NORMED);
}
void BM_MatchTemplateCcoeffNormed(benchmark::State& state) {
  MatchTemplateBench(state, cv::TM_CCOEFF_NORMED);
}

void Sizes(benchmark::internal::Benchmark* b) {
  for (int t : {7, 11, 15, 21}) {
    for (int s : {16, 32, 64, 128}) b->Args({t, s});
  }
  b->ArgNames({"t", "s"});
}

BENCHMARK(BM_NavCorimg)->Apply(Sizes);
BENCHMARK(BM_MatchTemplateCcorrNormed)->Apply(Sizes);
BENCHMARK(BM_MatchTemplateCcoeffNormed)->Apply(Sizes);
BENCHMARK(BM_NavCorimgWithPeak)->Args({11, 64})->ArgNames({"t", "s"});

}  // namespace

int main(int argc, char** argv) {
  for (const std::string& k : vo::NavCorimgSupportedKernels()) {
    benchmark::RegisterBenchmark(("BM_NavCorimgKernel/" + k).c_str(), BM_NavCorimgKernel, k)
        ->Args({11, 64})
        ->ArgNames({"t", "s"});
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
