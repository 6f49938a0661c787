// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// EuRoC readers on arbitrary bytes. The first byte selects the file the rest
// of the input replaces in a small valid mav0 copy (fuzz/data/euroc, built in
// a temp folder once per process):
//   0: a camera sensor.yaml          → ReadEurocCameraYaml
//   1: cam0/data.csv                 → EurocSequence::Open
//   2: imu0/data.csv                 → EurocSequence::Open
//   3: imu0/sensor.yaml              → EurocSequence::Open
//   4: gt/cam0_T_W_C0_tum.txt         → EurocSequence::Open
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "fuzz_util.h"
#include "vo/io/euroc.h"

namespace fs = std::filesystem;

namespace {
const std::string& Root() {
  static const std::string root = [] {
    const fs::path dst = fs::path(vo_fuzz::TempDir()) / "euroc";
    fs::remove_all(dst);
    fs::copy(VO_EUROC_DIR, dst, fs::copy_options::recursive);
    return dst.string();
  }();
  return root;
}

// Restores the pristine copy of one file after a case.
void Restore(const std::string& rel) {
  const fs::path dst = fs::path(Root()) / rel;
  const fs::path src = fs::path(VO_EUROC_DIR) / rel;
  std::error_code ec;
  fs::copy_file(src, dst, fs::copy_options::overwrite_existing, ec);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int which = data[0] % 5;
  ++data;
  --size;
  if (which == 0) {
    const std::string path = vo_fuzz::TempDir() + "/sensor.yaml";
    vo_fuzz::WriteFile(path, data, size);
    (void)vo::ReadEurocCameraYaml(path);
    return 0;
  }
  static const char* kRel[] = {"", "mav0/cam0/data.csv", "mav0/imu0/data.csv",
                               "mav0/imu0/sensor.yaml", "gt/cam0_T_W_C0_tum.txt"};
  const std::string rel = kRel[which];
  vo_fuzz::WriteFile((fs::path(Root()) / rel).string(), data, size);
  auto seq = vo::EurocSequence::Open(Root());
  if (seq.ok() && seq->size() > 1 && seq->has_imu()) {
    (void)seq->GyroPrior(seq->timestamp_ns(0), seq->timestamp_ns(1));
    (void)seq->MeanGyro(seq->timestamp_ns(0), seq->timestamp_ns(seq->size() - 1));
  }
  Restore(rel);
  return 0;
}
