// Copyright (c) 2026 The vo authors. BSD-3-Clause.
// A plugin built for the previous stage API (VO_STAGE_API_VERSION - 1):
// LoadPlugin must refuse it with a message that says so.
#include "vo/plugin.h"

namespace {
int Register(const char** error) {
  *error = "must never be called";
  return 1;
}
}  // namespace

extern "C" VO_PLUGIN_EXPORT const VoPluginInfo* vo_plugin_info(void) {
  static const VoPluginInfo info = {VO_STAGE_API_VERSION - 1, "from_the_past", &Register};
  return &info;
}
