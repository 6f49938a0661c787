// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Helpers for the file-based fuzz targets: the readers take paths, so each
// input is written to a per-process temporary file first.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace vo_fuzz {

inline std::string TempDir() {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/vo_fuzz_XXXXXX";
    const char* d = mkdtemp(tmpl);
    return std::string(d ? d : "/tmp");
  }();
  return dir;
}

inline void WriteFile(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

}  // namespace vo_fuzz
