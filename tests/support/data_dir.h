// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Where the tests find ../shared/data (the real sequences): $VO_DATA_DIR, else
// the folder beside the source tree. A test that needs a file there skips with
// the path it lacks.
#pragma once

#include <cstdlib>
#include <string>

namespace vo {
namespace testing {

inline std::string SharedDataDir() {
  const char* env = std::getenv("VO_DATA_DIR");
  return env != nullptr ? std::string(env) : std::string(VO_SOURCE_DIR) + "/../shared/data";
}

}  // namespace testing
}  // namespace vo
