// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Arbitrary bytes as a KITTI calib.txt → ReadKittiCalib (file-based: the
// reader has no string entry point). A returned camera must validate apart
// from the image size, which comes from the images.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz_util.h"
#include "vo/io/kitti.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = vo_fuzz::TempDir() + "/calib.txt";
  vo_fuzz::WriteFile(path, data, size);
  auto cam = vo::ReadKittiCalib(path);
  if (cam.ok()) {
    // Accepted calibrations must be physically sensible.
    if (!(std::isfinite(cam->fx) && cam->fx > 0 && std::isfinite(cam->fy) && cam->fy > 0 &&
          std::isfinite(cam->baseline) && cam->baseline > 0 && cam->baseline <= 5.0 &&
          std::isfinite(cam->cx) && std::isfinite(cam->cy))) {
      std::abort();
    }
  }
  return 0;
}
