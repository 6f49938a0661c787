// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// A pipeline built from one of configs/<preset>.yaml, for the preset tests,
// and the preset's text for tests that run it with one option changed.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

#include "vo/camera.h"
#include "vo/config.h"
#include "vo/pipeline.h"

namespace vo {
namespace testing {

inline StatusOr<Pipeline> BuildFromConfig(const ConfigNode& root, const StereoCamera& camera) {
  PipelineBuilder b;
  VO_RETURN_IF_ERROR(b.FromConfig(root));
  b.SetCamera(camera);
  return b.Build();
}

inline StatusOr<Pipeline> BuildPreset(const std::string& preset, const StereoCamera& camera) {
  VO_ASSIGN_OR_RETURN(ConfigNode root,
                      ConfigNode::LoadFile(std::string(VO_SOURCE_DIR) + "/configs/" + preset + ".yaml"));
  return BuildFromConfig(root, camera);
}

/// configs/<preset>.yaml as text; empty when it cannot be read.
inline std::string PresetText(const std::string& preset) {
  std::ifstream in(std::string(VO_SOURCE_DIR) + "/configs/" + preset + ".yaml");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Replaces the first occurrence of `key` in `yaml` by `value`; false (and
/// `yaml` unchanged) when `key` does not occur.
inline bool ReplaceFirst(std::string* yaml, const std::string& key, const std::string& value) {
  const std::size_t at = yaml->find(key);
  if (at == std::string::npos) return false;
  yaml->replace(at, key.size(), value);
  return true;
}

}  // namespace testing
}  // namespace vo
