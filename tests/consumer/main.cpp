// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Links vo::vo from an installed tree, builds a pipeline from a YAML file and
// runs it on a synthetic sequence (a textured plane, camera moving along x).
// Exit 0 when the recovered motion is right.
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "vo/vo.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: vo_consumer CONFIG.yaml\n");
    return 2;
  }
  auto root = vo::ConfigNode::LoadFile(argv[1]);
  if (!root.ok()) {
    std::fprintf(stderr, "%s\n", root.status().ToString().c_str());
    return 2;
  }
  vo::StereoCamera camera;
  camera.fx = camera.fy = 400;
  camera.cx = 199.5;
  camera.cy = 149.5;
  camera.baseline = 0.2;
  camera.width = 400;
  camera.height = 300;
  vo::PipelineBuilder builder;
  vo::Status s = builder.FromConfig(*root);
  if (!s.ok()) {
    std::fprintf(stderr, "%s\n", s.ToString().c_str());
    return 2;
  }
  builder.SetCamera(camera);
  auto pipeline = builder.Build();
  if (!pipeline.ok()) {
    std::fprintf(stderr, "%s\n", pipeline.status().ToString().c_str());
    return 2;
  }
  // Plane at 4 m: 20 px disparity; 6 px image motion per frame = 6 cm.
  cv::RNG rng(11);
  cv::Mat t(360, 700, CV_32FC1);
  rng.fill(t, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(t, t, cv::Size(0, 0), 1.6);
  cv::normalize(t, t, 10, 245, cv::NORM_MINMAX);
  cv::Mat texture;
  t.convertTo(texture, CV_8UC1);
  const int frames = 6;
  for (int k = 0; k < frames; ++k) {
    vo::StereoFrame f;
    f.index = k;
    f.timestamp = 0.1 * k;
    f.left = texture(cv::Rect(20 + 6 * k, 30, 400, 300)).clone();
    f.right = texture(cv::Rect(40 + 6 * k, 30, 400, 300)).clone();
    auto r = pipeline->Process(f);
    if (!r.ok()) {
      std::fprintf(stderr, "frame %d: %s\n", k, r.status().ToString().c_str());
      return 1;
    }
    std::printf("frame %d success=%d inliers=%d x=%.4f %s\n", k, r->success ? 1 : 0,
                r->num_inliers, r->T_world_curr.translation().x(), r->failure_reason.c_str());
  }
  const double x = pipeline->T_world_curr().translation().x();
  const double expected = (frames - 1) * 0.06;
  std::printf("travelled %.4f m, expected %.4f m\n", x, expected);
  return std::abs(x - expected) < 0.05 ? 0 : 1;
}
