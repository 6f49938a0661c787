// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Ground-truth camera trajectories (T_world_cam, world = first camera; x right,
// y down, z forward). The first six follow Johansson's experiments (Table 4.1);
// "drive" is a KITTI-like car drive. Motion steps are applied in the current
// camera frame: T_world_curr = T_world_prev * T_prev_curr.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "vo/status.h"

namespace vo {
namespace sim {

using Poses = std::vector<Eigen::Isometry3d>;

/// Standing still: every pose is the origin plus independent Gaussian jitter of
/// `vibration_m` (per axis) and `vibration_deg` (per axis); 59 frames as in
/// Johansson 4.3.
Poses StillTrajectory(int frames = 59, double vibration_m = 2e-4, double vibration_deg = 0.01,
                      std::uint64_t seed = 1);
/// 90 deg about the vertical axis (camera y) in equal steps (91 frames: 1 deg each).
Poses Rotate90Trajectory(int frames = 91);
/// `distance_m` forward along camera z in equal steps.
Poses ForwardTrajectory(int frames = 91, double distance_m = 0.9);
/// `distance_m` to the right along camera x in equal steps.
Poses SidewaysTrajectory(int frames = 91, double distance_m = 0.9);
/// A hand-held walk mixing all six degrees of freedom: ~0.9 m forward, +-0.15 m
/// sideways, +-5 cm vertical, yaw +-20 deg, pitch +-5 deg, roll +-3 deg.
Poses FreeTrajectory(int frames = 121);
/// Johansson 4.8 synthetic sequence (150 motions, 151 poses): 20 x 1 cm forward,
/// 45 x 1 deg yaw, repeated twice, then 20 x 1 cm to the right. The yaw turns
/// left (towards -x), which reproduces his ground truth end point (Table 4.7:
/// x = -0.1421 m, |z| = 0.5414 m; his z axis points backwards).
Poses Johansson6Trajectory();
/// Car-like drive at ~`metres_per_frame` (10 Hz KITTI: ~1 m/frame) with gentle
/// curves (radius >= ~110 m), speed variation +-10 % and pitch/roll of a few
/// tenths of a degree; default 551 frames ≈ 550 m.
Poses DriveTrajectory(int frames = 551, double metres_per_frame = 1.0, std::uint64_t seed = 1);

/// By name: still rotate90 forward sideways free johansson6 drive. frames < 0
/// → default length (johansson6 has 151 poses; a smaller frames truncates it).
StatusOr<Poses> MakeTrajectory(const std::string& name, int frames = -1, std::uint64_t seed = 1);

/// Sum of |t_{i+1} - t_i| (metres).
double PathLength(const Poses& poses);

}  // namespace sim
}  // namespace vo
