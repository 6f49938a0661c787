// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Cameras shared by the unit tests.
#pragma once

#include "vo/camera.h"

namespace vo {
namespace testing {

/// The rectified camera of KITTI odometry sequence 06 (calib.txt P0/P1).
inline StereoCamera Kitti06Camera() {
  StereoCamera c;
  c.fx = c.fy = 707.0912;
  c.cx = 601.8873;
  c.cy = 183.1104;
  c.baseline = 0.5371;
  c.width = 1226;
  c.height = 370;
  return c;
}

}  // namespace testing
}  // namespace vo
