// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Run-time plugins: a shared library that adds stages to the registries.
//
// A plugin defines one C entry point:
//
//   extern "C" VO_PLUGIN_EXPORT const VoPluginInfo* vo_plugin_info(void);
//
// returning a static VoPluginInfo whose api_version must equal
// VO_STAGE_API_VERSION of the vo it is loaded into (see docs/plugins.md for the
// stability promise), and whose register_stages() calls Registry<…>::Register.
// The plugin links against the same libvo shared library.
#pragma once

#include <string>
#include <vector>

#include "vo/status.h"

/// Major version of the stage API. Bumped on any incompatible change to the
/// stage interfaces, types.h or registry.h; plugins built for another major
/// version are refused.
#define VO_STAGE_API_VERSION 9

#if defined(_WIN32)
#define VO_PLUGIN_EXPORT __declspec(dllexport)
#else
#define VO_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

extern "C" {
struct VoPluginInfo {
  int api_version;          ///< VO_STAGE_API_VERSION the plugin was built for
  const char* name;         ///< plugin name, for messages
  /// Registers the plugin's stages; returns 0 on success, else non-zero and
  /// may set *error to a static message.
  int (*register_stages)(const char** error);
};
typedef const VoPluginInfo* (*VoPluginInfoFn)(void);
}

namespace vo {

/// Loads a plugin shared library and registers its stages. Errors: file
/// missing, not a shared library, no `vo_plugin_info` symbol, API version
/// mismatch (names both versions), registration failure. Loading the same
/// path twice is a no-op.
Status LoadPlugin(const std::string& path);
/// Paths of the plugins loaded so far.
std::vector<std::string> LoadedPlugins();

}  // namespace vo
