// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// A pipeline built from one of configs/<preset>.yaml, for the preset tests.
#pragma once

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

}  // namespace testing
}  // namespace vo
