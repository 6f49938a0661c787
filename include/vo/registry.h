// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Create stages by name, for configs and plugins.
//
//   VO_ASSIGN_OR_RETURN(std::unique_ptr<Detector> d,
//                       Registry<Detector>::Create("forstner", options_node));
//
// Built-in stages are registered explicitly on first use of any registry
// (no static self-registration). Plugins add stages through LoadPlugin().
// Thread-safe.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vo/config.h"
#include "vo/status.h"

namespace vo {

template <typename StageT>
class Registry {
 public:
  using Factory =
      std::function<StatusOr<std::unique_ptr<StageT>>(const ConfigNode& options)>;

  /// Adds a factory. A name already present is an error (names are unique).
  static Status Register(const std::string& name, Factory factory);
  /// Creates stage `name` from its options node (may be empty: defaults).
  /// Unknown name: NotFound listing the known names.
  static StatusOr<std::unique_ptr<StageT>> Create(const std::string& name,
                                                  const ConfigNode& options);
  static bool Has(const std::string& name);
  /// Sorted names of all registered implementations.
  static std::vector<std::string> Names();
};

class Detector;
class StereoMatcher;
class Tracker;
class OutlierRejector;
class MotionSolver;
class Refiner;
extern template class Registry<Detector>;
extern template class Registry<StereoMatcher>;
extern template class Registry<Tracker>;
extern template class Registry<OutlierRejector>;
extern template class Registry<MotionSolver>;
extern template class Registry<Refiner>;

/// Helper for factories: reads Options from the node and calls `make`.
template <typename StageT, typename Options, typename MakeFn>
typename Registry<StageT>::Factory OptionsFactory(MakeFn make) {
  return [make](const ConfigNode& node) -> StatusOr<std::unique_ptr<StageT>> {
    Options options;
    VO_RETURN_IF_ERROR(ReadOptions(node, &options));
    return make(options);
  };
}

}  // namespace vo
