// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Explicit registration of every stage shipped with vo (no static
// self-registration: STYLE.md practice 3).
#include "vo/registry.h"

namespace vo {
namespace internal {

void RegisterBuiltinStages() {}

}  // namespace internal
}  // namespace vo
