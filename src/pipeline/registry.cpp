// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/registry.h"

#include <algorithm>
#include <map>
#include <mutex>

#include "vo/detector.h"
#include "vo/motion_solver.h"
#include "vo/outlier_rejector.h"
#include "vo/refiner.h"
#include "vo/stereo_matcher.h"
#include "vo/tracker.h"

namespace vo {
namespace internal {
// Defined in builtin_stages.cpp: registers every stage shipped with vo.
void RegisterBuiltinStages();

std::recursive_mutex& RegistryMutex() {
  static std::recursive_mutex m;
  return m;
}

// Called under the registry mutex by every public registry function, so the
// built-ins are present before anything is looked up or added.
void EnsureBuiltinsRegistered() {
  static bool done = false;
  if (done) return;
  done = true;
  RegisterBuiltinStages();
}
}  // namespace internal

namespace {
template <typename StageT>
std::map<std::string, typename Registry<StageT>::Factory>& Table() {
  static std::map<std::string, typename Registry<StageT>::Factory> table;
  return table;
}
}  // namespace

template <typename StageT>
Status Registry<StageT>::Register(const std::string& name, Factory factory) {
  std::lock_guard<std::recursive_mutex> lock(internal::RegistryMutex());
  internal::EnsureBuiltinsRegistered();
  if (name.empty()) return InvalidArgumentError(std::string(StageT::kStageKind) + ": empty name");
  if (!factory) return InvalidArgumentError(std::string(StageT::kStageKind) + " '" + name + "': null factory");
  auto& table = Table<StageT>();
  if (table.count(name) != 0) {
    return InvalidArgumentError(std::string(StageT::kStageKind) + " '" + name +
                                "' is already registered");
  }
  table.emplace(name, std::move(factory));
  return OkStatus();
}

template <typename StageT>
std::vector<std::string> Registry<StageT>::Names() {
  std::lock_guard<std::recursive_mutex> lock(internal::RegistryMutex());
  internal::EnsureBuiltinsRegistered();
  std::vector<std::string> names;
  for (const auto& kv : Table<StageT>()) names.push_back(kv.first);
  return names;  // std::map keeps them sorted
}

template <typename StageT>
bool Registry<StageT>::Has(const std::string& name) {
  std::lock_guard<std::recursive_mutex> lock(internal::RegistryMutex());
  internal::EnsureBuiltinsRegistered();
  return Table<StageT>().count(name) != 0;
}

template <typename StageT>
StatusOr<std::unique_ptr<StageT>> Registry<StageT>::Create(const std::string& name,
                                                           const ConfigNode& options) {
  Factory factory;
  {
    std::lock_guard<std::recursive_mutex> lock(internal::RegistryMutex());
    internal::EnsureBuiltinsRegistered();
    auto& table = Table<StageT>();
    auto it = table.find(name);
    if (it == table.end()) {
      std::string known;
      for (const auto& kv : table) known += (known.empty() ? "" : ", ") + kv.first;
      return NotFoundError("unknown " + std::string(StageT::kStageKind) + " '" + name +
                           "' (known: " + (known.empty() ? "none" : known) + ")");
    }
    factory = it->second;
  }
  StatusOr<std::unique_ptr<StageT>> stage = factory(options);
  if (!stage.ok()) return stage.status();
  if (*stage == nullptr) {
    return InternalError(std::string(StageT::kStageKind) + " '" + name +
                         "': factory returned null");
  }
  return stage;
}

template class Registry<Detector>;
template class Registry<StereoMatcher>;
template class Registry<Tracker>;
template class Registry<OutlierRejector>;
template class Registry<MotionSolver>;
template class Registry<Refiner>;

}  // namespace vo
