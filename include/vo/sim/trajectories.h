// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Ground-truth camera trajectories (T_world_cam, world = first camera; x right,
// y down, z forward). The first six follow Johansson's experiments (Table 4.1);
// "drive" is a KITTI-like car drive. Motion steps are applied in the current
// camera frame: T_world_curr = T_world_prev * T_prev_curr.
// The issue-12 trajectories (town, highway, rover, handheld: "test worlds as
// hard as users' data") are exact by construction and deterministic by seed;
// rover and handheld start tilted, so their world is the first camera's
// position with gravity along +y (levelled) and T_world_cam[0] is a pure
// rotation; town and highway start level (T_world_cam[0] = identity).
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

/// Town drive at 10 Hz (issue 12): straight runs and 90 deg corners with
/// piecewise-constant curvature (straight -> arc -> straight, the yaw rate
/// switched on and off between two frames, no clothoid), corners alternating
/// left/right (a zig-zag route that never crosses itself), each of 19-22
/// frames at a cruise speed of 8.5-10 m/s (radius 10-14 m, 4.1-4.7 deg of yaw
/// per frame); before the third corner a stop: braking at 3 m/s^2, 20-40
/// frames at rest, starting again at 3 m/s^2. The first 300 frames hold >= 3
/// corners and the stop. Body pitch follows the acceleration (0.15 deg per
/// m/s^2) and roll the lateral acceleration (0.12 deg per m/s^2, outwards),
/// both lagging with 0.15 s; +-1 cm bounce.
Poses TownTrajectory(int frames = 300, std::uint64_t seed = 1);
/// Highway drive at 10 Hz (issue 12): 25.7-29.3 m/s (2.57-2.93 m/frame)
/// along a three-lane road whose centre line curves gently (|curvature| <=
/// 0.0018 1/m, radius >= 555 m), starting in the middle lane (offset 0;
/// lanes at -3.5, 0, +3.5 m); lane changes of 3.5 m over 3-4 s (raised-cosine
/// lateral profile, heading = road heading + atan(lateral rate / speed)) every
/// 3-6 s; pitch and roll of a few tenths of a degree. `road_centre` (may be
/// null) receives the centre line, one pose per frame, for MakeHighwayWorld.
Poses HighwayTrajectory(int frames = 300, std::uint64_t seed = 1, Poses* road_centre = nullptr);
/// Mars-rover-like drive (issue 12), frames at 1 Hz: legs of 2-5 m at 6-9 cm
/// per frame on gentle arcs (|curvature| <= 0.04 1/m), separated by point turns of 30-90 deg at 5-10
/// deg per frame. The camera is 1.4 m above the ground at y = +1.4, pitched
/// down 20 deg, 0.3 m ahead of the turning centre (so a point turn also moves
/// it by 2.6-5.2 cm per frame). Rough ground: body pitch and roll within
/// +-3 deg, changing by up to ~1 deg per frame (two sinusoids each of 1.2-3.4
/// m wavelength in odometer distance, 0.35 m of which per radian of turning),
/// +-3 cm of bounce.
Poses RoverTrajectory(int frames = 300, std::uint64_t seed = 1);

/// Issue 15: the rover drive with its platform's dead-reckoned prior.
struct RoverSlipDrive {
  Poses T_world_cam;  ///< ground truth, as RoverTrajectory
  /// The platform's dead-reckoned pose per frame in its own start frame
  /// (T_start_platform[0] = identity): wheel odometry + IMU.
  Poses T_start_platform;
  /// The camera in the platform (body) frame: 1.4 m up, pitched down 20 deg,
  /// 0.3 m ahead of the turning centre.
  Eigen::Isometry3d T_platform_cam = Eigen::Isometry3d::Identity();
  /// Per frame i, the slip of the motion into frame i (1 - true / wheel
  /// distance; 0 for frame 0 and point turns, 1 while stuck).
  std::vector<double> slip;
  /// Frames (inclusive) whose motion into them is stuck: the wheels say 8 cm,
  /// the rover does not move; -1 when the run is too short to hold them.
  int stuck_first = -1, stuck_last = -1;
};
/// RoverTrajectory(frames, seed)'s legs and turns (the same draws) with a
/// stuck stretch of frames / 15 (5-20) frames inserted at the first driving
/// frame after frames / 3, and the dead-reckoned prior: slip 15-40 % (mean
/// 27.5 %) varying along the path (two sinusoids of 3-5 m and 1.5-2.5 m),
/// heading from a gyro biased by 0.01-0.02 deg per frame with 0.005 deg of
/// noise, pitch and roll true (gravity), no vertical motion.
RoverSlipDrive RoverSlipTrajectory(int frames = 300, std::uint64_t seed = 1);
/// EuRoC-like hand-held 6-DoF motion at 20 Hz (issue 12) in MakeLabWorld:
/// a loop around an ellipse (semi-axes 1.8 x 2.4 m around (0, 2.4) m, start at
/// the origin) at 0.5-1.5 m/s whose target speed jumps every 1-3 s (reached
/// at 4 m/s^2), +-10 cm sideways/vertical wobble; the camera looks ahead and
/// 35 deg inwards, and every 1-2.5 s its yaw, pitch or roll target (in turn)
/// jumps (yaw +-20-45 deg, pitch -30..+15, roll +-10-25) plus a 1-2 Hz
/// tremor; the orientation follows with half the error per frame, at most
/// 4.5 deg per frame (90 deg/s), so the rotation rate jumps within a frame.
/// Stays >= 2 m from the walls, >= 1 m from the lab's furniture and column.
Poses HandheldTrajectory(int frames = 300, std::uint64_t seed = 1);

/// By name: still rotate90 forward sideways free johansson6 drive town highway
/// rover rover_slip handheld. frames < 0 → default length (johansson6 has 151 poses; a
/// smaller frames truncates it; the issue-12 trajectories have 300).
StatusOr<Poses> MakeTrajectory(const std::string& name, int frames = -1, std::uint64_t seed = 1);

/// Sum of |t_{i+1} - t_i| (metres).
double PathLength(const Poses& poses);

}  // namespace sim
}  // namespace vo
