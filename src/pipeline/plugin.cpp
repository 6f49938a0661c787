// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/plugin.h"

#include <dlfcn.h>
#include <sys/stat.h>

#include <mutex>

namespace vo {
namespace {
std::mutex& PluginMutex() {
  static std::mutex m;
  return m;
}
std::vector<std::string>& Loaded() {
  static std::vector<std::string> loaded;
  return loaded;
}
}  // namespace

Status LoadPlugin(const std::string& path) {
  std::lock_guard<std::mutex> lock(PluginMutex());
  for (const std::string& p : Loaded()) {
    if (p == path) return OkStatus();
  }
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return NotFoundError("plugin '" + path + "' does not exist");
  if (!S_ISREG(st.st_mode)) return InvalidArgumentError("plugin '" + path + "' is not a file");
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* err = dlerror();
    return InvalidArgumentError("plugin '" + path + "' is not a loadable shared library: " +
                                (err ? err : "unknown error"));
  }
  dlerror();
  void* sym = dlsym(handle, "vo_plugin_info");
  if (sym == nullptr) {
    dlclose(handle);
    return InvalidArgumentError("plugin '" + path +
                                "' is not a vo plugin: no symbol 'vo_plugin_info'");
  }
  auto info_fn = reinterpret_cast<VoPluginInfoFn>(sym);
  const VoPluginInfo* info = info_fn();
  if (info == nullptr) {
    dlclose(handle);
    return InvalidArgumentError("plugin '" + path + "': vo_plugin_info() returned null");
  }
  if (info->api_version != VO_STAGE_API_VERSION) {
    // Copy what the message needs: `info` lives in the library we unload.
    const std::string name = info->name ? info->name : "?";
    const int version = info->api_version;
    dlclose(handle);
    return FailedPreconditionError(
        "plugin '" + path + "' (" + name + ") was built for stage API version " +
        std::to_string(version) + " but this vo provides version " +
        std::to_string(VO_STAGE_API_VERSION) + "; rebuild the plugin against this vo" +
        (version < VO_STAGE_API_VERSION
             ? " (it is older: the stage API changes since are listed in docs/plugins.md)"
             : ""));
  }
  if (info->register_stages == nullptr) {
    dlclose(handle);
    return InvalidArgumentError("plugin '" + path + "': no register_stages function");
  }
  const char* error = nullptr;
  if (info->register_stages(&error) != 0) {
    // The handle stays open: the plugin may have registered some factories.
    return InvalidArgumentError("plugin '" + path + "' failed to register its stages: " +
                                (error ? error : "no reason given"));
  }
  // Kept loaded for the process lifetime: registered factories point into it.
  Loaded().push_back(path);
  return OkStatus();
}

std::vector<std::string> LoadedPlugins() {
  std::lock_guard<std::mutex> lock(PluginMutex());
  return Loaded();
}

}  // namespace vo
