// vo-bench-libs: vo_core vo_detector_forstner vo_detector_box_sum vo_detector_fast_grid vo_detector_fast9 vo_detector_blur_measure vo_detector_brief vo_detector_gaussian_u8
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The two built-in detectors on the first left image of kitti-06 (1241x376),
// single thread: the Förstner interest image alone, the full Förstner
// detection (interest image, grid selection, subpixel refinement; 200 and 50
// features) and fast_grid with its default options. Figures in
// docs/performance.md.
#include <cstdlib>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "vo/detector/fast_grid.h"
#include "vo/detector/forstner.h"
#include "vo/frame_state.h"

namespace {

const std::vector<cv::Mat>& Pyramid(std::string* error) {
  static std::string err;
  static const std::vector<cv::Mat> pyr = [] {
    std::vector<cv::Mat> p;
    const char* env = std::getenv("VO_DATA_DIR");
    const std::string dir = env ? env : std::string(VO_SOURCE_DIR) + "/../shared/data";
    const std::string path = dir + "/kitti-06-000-050/image_0/000000.png";
    const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (img.empty()) {
      err = "needs " + path;
      return p;
    }
    vo::BuildPyramid(img, 3, &p);
    return p;
  }();
  *error = err;
  return pyr;
}

void BM_ForstnerInterestImage(benchmark::State& state) {
  cv::setNumThreads(1);
  std::string error;
  const auto& pyr = Pyramid(&error);
  if (!error.empty()) return state.SkipWithError(error.c_str());
  cv::Mat interest;
  for (auto _ : state) {
    vo::Status st = vo::ForstnerInterestImage(pyr[0], vo::ForstnerOptions(), &interest);
    benchmark::DoNotOptimize(interest.data);
    if (!st.ok()) state.SkipWithError(st.ToString().c_str());
  }
}

void RunDetector(benchmark::State& state, vo::Detector& d) {
  std::string error;
  const auto& pyr = Pyramid(&error);
  if (!error.empty()) return state.SkipWithError(error.c_str());
  vo::FeatureSet fs;
  for (auto _ : state) {
    fs.clear();
    vo::Status st = d.Detect(pyr, vo::ImageSide::kLeft, {}, &fs);
    benchmark::DoNotOptimize(fs.features.data());
    if (!st.ok()) state.SkipWithError(st.ToString().c_str());
  }
  state.counters["features"] = static_cast<double>(fs.size());
}

void BM_Forstner(benchmark::State& state) {
  cv::setNumThreads(1);
  vo::ForstnerOptions o;
  o.max_features = static_cast<int>(state.range(0));
  auto d = vo::MakeForstnerDetector(o);
  if (!d.ok()) return state.SkipWithError(d.status().ToString().c_str());
  RunDetector(state, **d);
}

void BM_FastGrid(benchmark::State& state) {
  cv::setNumThreads(1);
  auto d = vo::MakeFastGridDetector();
  if (!d.ok()) return state.SkipWithError(d.status().ToString().c_str());
  RunDetector(state, **d);
}

BENCHMARK(BM_ForstnerInterestImage)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Forstner)->Arg(50)->Arg(200)->ArgName("max_features")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastGrid)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
