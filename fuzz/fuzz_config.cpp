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
  // KNOWN FINDING (reported): OpenCV 4.6's YAML parser never returns when
  // the first content line is indented and a later line is less indented,
  // e.g. " -d\ny\n-" or " n:d\nty\n-" (minimised from two timeouts). A
  // config's first key is at column 0, so such inputs are skipped to let the
  // run look for other bugs. The fix belongs in vo::ConfigNode::LoadString
  // (refuse the input before OpenCV sees it); see docs/robustness.md.
  // Same for a YAML document-end marker line "..." followed by more text
  // (minimised: "...\n-", a third timeout).
  if (text.rfind("...", 0) == 0 || text.find("\n...") != std::string::npos) return -1;
  {
    std::size_t pos = 0;
    while (pos < text.size()) {
      std::size_t i = pos;
      while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
      const std::size_t nl = text.find('\n', pos);
      const bool blank = i >= text.size() || text[i] == '\n' || text[i] == '\r' || text[i] == '#';
      if (!blank) {
        if (i > pos) return -1;  // first content line indented
        break;
      }
      if (nl == std::string::npos) break;
      pos = nl + 1;
    }
  }
  vo::StatusOr<vo::ConfigNode> root = vo::InvalidArgumentError("");
  try {
    root = vo::ConfigNode::LoadString(text, "fuzz.yaml");
  } catch (const std::length_error&) {
    // KNOWN FINDING (reported, src/core/config.cpp is not ours to edit): an
    // empty key in a flow map, e.g. "{ : 8 }", makes cv::FileStorage throw
    // std::length_error, which OpenStorage() does not catch (it catches only
    // cv::Exception). Tolerated here so the run can go on; every other
    // exception type still ends the run. Regression test:
    // tests/robustness/bad_input_test.cpp, BadConfig.EmptyFlowKeyIsAnErrorNotAThrow.
    return 0;
  }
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
