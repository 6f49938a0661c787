// vo-bench-libs: vo_core vo_detector_brief vo_detector_gaussian_u8
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Our BRIEF (Johansson 3.5.1) vs OpenCV's ORB descriptor (rBRIEF) on the same
// FAST keypoints of a KITTI image, and our popcount Hamming matching vs
// cv::BFMatcher(NORM_HAMMING). Figures are recorded in docs/johansson.md.
#include <algorithm>
#include <cstdlib>
#include <string>

#include <benchmark/benchmark.h>

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vo/descriptor/brief.h"

namespace {

struct Data {
  cv::Mat image;
  std::vector<cv::KeyPoint> kps;  // 1000 strongest FAST corners, >= 32 px from the edges
  std::vector<vo::Feature2D> features;
  std::string error;
};

const Data& GetData() {
  static const Data d = [] {
    Data d;
    const char* env = std::getenv("VO_DATA_DIR");
    const std::string dir = env ? env : std::string(VO_SOURCE_DIR) + "/../shared/data";
    const std::string path = dir + "/kitti-06-000-050/image_0/000000.png";
    d.image = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (d.image.empty()) {
      d.error = "needs " + path;
      return d;
    }
    std::vector<cv::KeyPoint> all;
    cv::FAST(d.image, all, 15, true);
    all.erase(std::remove_if(all.begin(), all.end(),
                             [&](const cv::KeyPoint& k) {
                               return k.pt.x < 32 || k.pt.y < 32 || k.pt.x >= d.image.cols - 32 ||
                                      k.pt.y >= d.image.rows - 32;
                             }),
              all.end());
    cv::KeyPointsFilter::retainBest(all, 1000);
    d.kps = all;
    for (const cv::KeyPoint& k : all) {
      vo::Feature2D f;
      f.uv = Eigen::Vector2d(k.pt.x, k.pt.y);
      d.features.push_back(f);
    }
    return d;
  }();
  return d;
}

void BM_VoBriefCompute(benchmark::State& state) {
  const Data& d = GetData();
  if (!d.error.empty()) {
    state.SkipWithError(d.error.c_str());
    return;
  }
  auto ex = vo::BriefExtractor::Create();
  cv::Mat desc;
  for (auto _ : state) {
    std::vector<vo::Feature2D> f = d.features;
    (void)ex->Compute(d.image, &f, &desc);
    benchmark::DoNotOptimize(desc.data);
  }
  state.counters["keypoints"] = static_cast<double>(desc.rows);
  state.SetItemsProcessed(state.iterations() * desc.rows);
}
BENCHMARK(BM_VoBriefCompute)->Unit(benchmark::kMillisecond);

void BM_VoBriefDescribeOnly(benchmark::State& state) {  // without the Gaussian smoothing
  const Data& d = GetData();
  if (!d.error.empty()) {
    state.SkipWithError(d.error.c_str());
    return;
  }
  auto ex = vo::BriefExtractor::Create();
  cv::Mat smoothed;
  (void)ex->Smooth(d.image, &smoothed);
  std::vector<std::uint8_t> out(vo::kBriefBytes);
  for (auto _ : state) {
    for (const vo::Feature2D& f : d.features) {
      ex->DescribeSmoothed(smoothed, f.uv.x(), f.uv.y(), out.data());
      benchmark::DoNotOptimize(out.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * d.features.size());
}
BENCHMARK(BM_VoBriefDescribeOnly)->Unit(benchmark::kMillisecond);

void BM_OrbCompute(benchmark::State& state) {  // arg: ORB pyramid levels
  const Data& d = GetData();
  if (!d.error.empty()) {
    state.SkipWithError(d.error.c_str());
    return;
  }
  cv::Ptr<cv::ORB> orb = cv::ORB::create(1000, 1.2f, static_cast<int>(state.range(0)));
  cv::Mat desc;
  std::size_t n = 0;
  for (auto _ : state) {
    std::vector<cv::KeyPoint> k = d.kps;
    orb->compute(d.image, k, desc);
    n = k.size();
    benchmark::DoNotOptimize(desc.data);
  }
  state.counters["keypoints"] = static_cast<double>(n);
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_OrbCompute)->Arg(1)->Arg(8)->Unit(benchmark::kMillisecond);

cv::Mat VoDescriptors() {
  const Data& d = GetData();
  auto ex = vo::BriefExtractor::Create();
  std::vector<vo::Feature2D> f = d.features;
  cv::Mat desc;
  (void)ex->Compute(d.image, &f, &desc);
  return desc;
}

void BM_VoHammingAllPairs(benchmark::State& state) {  // N x N nearest neighbour
  const Data& d = GetData();
  if (!d.error.empty()) {
    state.SkipWithError(d.error.c_str());
    return;
  }
  const cv::Mat a = VoDescriptors();
  for (auto _ : state) {
    long sum = 0;
    for (int i = 0; i < a.rows; ++i) {
      int best = 257;
      const std::uint8_t* p = a.ptr<std::uint8_t>(i);
      for (int j = 0; j < a.rows; ++j) best = std::min(best, vo::HammingDistance(p, a.ptr<std::uint8_t>(j)));
      sum += best;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * a.rows * a.rows);
}
BENCHMARK(BM_VoHammingAllPairs)->Unit(benchmark::kMillisecond);

void BM_CvBFMatcherHamming(benchmark::State& state) {
  const Data& d = GetData();
  if (!d.error.empty()) {
    state.SkipWithError(d.error.c_str());
    return;
  }
  const cv::Mat a = VoDescriptors();
  cv::BFMatcher bf(cv::NORM_HAMMING);
  std::vector<cv::DMatch> m;
  for (auto _ : state) {
    bf.match(a, a, m);
    benchmark::DoNotOptimize(m.data());
  }
  state.SetItemsProcessed(state.iterations() * a.rows * a.rows);
}
BENCHMARK(BM_CvBFMatcherHamming)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
