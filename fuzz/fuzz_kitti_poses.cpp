// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Arbitrary bytes as a trajectory file → ReadKittiPoses and ReadTrajectory
// (KITTI and TUM). Accepted poses must be finite with an orthonormal rotation.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz_util.h"
#include "vo/io/trajectory.h"

namespace {
void CheckPoses(const std::vector<Eigen::Isometry3d>& poses) {
  for (const auto& T : poses) {
    if (!T.matrix().allFinite()) std::abort();
    const Eigen::Matrix3d R = T.linear();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-2) std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = vo_fuzz::TempDir() + "/poses.txt";
  vo_fuzz::WriteFile(path, data, size);
  auto kitti = vo::ReadKittiPoses(path);
  if (kitti.ok()) CheckPoses(*kitti);
  auto tum = vo::ReadTrajectory(path, vo::TrajectoryFormat::kTum);
  if (tum.ok()) {
    if (tum->timestamps.size() != tum->poses.size()) std::abort();
    CheckPoses(tum->poses);
  }
  return 0;
}
