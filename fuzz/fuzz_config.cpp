// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Arbitrary bytes → ConfigNode::LoadString → PipelineBuilder::FromConfig, and
// when a pipeline is described completely, Build() with the test camera. Any
// outcome but a vo::Status (crash, sanitizer report, escaping exception) is a
// finding. Inputs naming `plugins` are skipped: dlopen() of arbitrary files
// (any .so on the machine) is outside what a config parser can make safe.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "vo/config.h"
#include "vo/pipeline.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (text.find("plugin") != std::string::npos) return -1;
  // The inputs on which OpenCV 4.6's YAML parser hangs (an indented first
  // line, document markers, a top-level flow map followed by text) are now
  // refused by ConfigNode::LoadString itself, so they are fuzzed, not skipped.
  vo::StatusOr<vo::ConfigNode> root = vo::InvalidArgumentError("");
  // Any exception escaping LoadString is a finding (it used to leak
  // std::length_error from cv::FileStorage; fixed, regression test
  // BadConfig.EmptyFlowKeyIsAnErrorNotAThrow).
  root = vo::ConfigNode::LoadString(text, "fuzz.yaml");
  if (!root.ok()) return 0;
  vo::PipelineBuilder builder;
  if (!builder.FromConfig(*root).ok()) return 0;
  vo::StereoCamera cam;
  cam.fx = cam.fy = 500.0;
  cam.cx = 319.5;
  cam.cy = 239.5;
  cam.baseline = 0.12;
  cam.width = 640;
  cam.height = 480;
  builder.SetCamera(cam);
  auto pipeline = builder.Build();
  if (pipeline.ok()) (void)pipeline->EffectiveConfigYaml();
  return 0;
}
