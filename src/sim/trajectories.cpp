// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/sim/trajectories.h"

#include <cmath>

#include "sim/rng.h"
#include "sim/scene_util.h"
#include "vo/geometry/so3.h"

namespace vo {
namespace sim {
namespace {
constexpr double kDeg = M_PI / 180.0;

Eigen::Isometry3d Pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}
using internal::Rx;
using internal::Ry;
using internal::Rz;
}  // namespace

Poses StillTrajectory(int frames, double vib_m, double vib_deg, std::uint64_t seed) {
  internal::Rng rng(seed);
  Poses p;
  for (int i = 0; i < frames; ++i) {
    if (i == 0) {
      p.push_back(Eigen::Isometry3d::Identity());
      continue;
    }
    Eigen::Vector3d w, t;
    for (int k = 0; k < 3; ++k) w[k] = vib_deg * kDeg * rng.Gaussian();
    for (int k = 0; k < 3; ++k) t[k] = vib_m * rng.Gaussian();
    p.push_back(Pose(ExpSO3(w), t));
  }
  return p;
}

Poses Rotate90Trajectory(int frames) {
  Poses p;
  const int n = std::max(frames, 2);
  for (int i = 0; i < frames; ++i) {
    p.push_back(Pose(Ry(90.0 * kDeg * i / (n - 1)), Eigen::Vector3d::Zero()));
  }
  return p;
}

Poses ForwardTrajectory(int frames, double distance_m) {
  Poses p;
  const int n = std::max(frames, 2);
  for (int i = 0; i < frames; ++i) {
    p.push_back(Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, distance_m * i / (n - 1))));
  }
  return p;
}

Poses SidewaysTrajectory(int frames, double distance_m) {
  Poses p;
  const int n = std::max(frames, 2);
  for (int i = 0; i < frames; ++i) {
    p.push_back(Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(distance_m * i / (n - 1), 0, 0)));
  }
  return p;
}

Poses FreeTrajectory(int frames) {
  Poses p;
  const int n = std::max(frames, 2);
  for (int i = 0; i < frames; ++i) {
    const double s = static_cast<double>(i) / (n - 1);
    const double w = 2 * M_PI * s;
    const Eigen::Vector3d t(0.15 * std::sin(w), 0.05 * std::sin(2 * w), 0.9 * s);
    const Eigen::Matrix3d R =
        Ry(20 * kDeg * std::sin(w)) * Rx(5 * kDeg * std::sin(2 * w)) * Rz(3 * kDeg * std::sin(3 * w));
    p.push_back(Pose(R, t));
  }
  return p;
}

Poses Johansson6Trajectory() {
  Poses p{Eigen::Isometry3d::Identity()};
  auto step = [&](const Eigen::Isometry3d& T_prev_curr, int count) {
    for (int k = 0; k < count; ++k) p.push_back(p.back() * T_prev_curr);
  };
  const Eigen::Isometry3d fwd = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.01));
  const Eigen::Isometry3d yaw = Pose(Ry(-1.0 * kDeg), Eigen::Vector3d::Zero());
  const Eigen::Isometry3d right = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.01, 0, 0));
  for (int r = 0; r < 2; ++r) {
    step(fwd, 20);
    step(yaw, 45);
  }
  step(right, 20);
  return p;
}

Poses DriveTrajectory(int frames, double mpf, std::uint64_t seed) {
  internal::Rng rng(seed);
  const double ph1 = rng.Uniform(0, 2 * M_PI), ph2 = rng.Uniform(0, 2 * M_PI),
               ph3 = rng.Uniform(0, 2 * M_PI);
  Poses p;
  double s = 0.0, heading = 0.0;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  for (int i = 0; i < frames; ++i) {
    const Eigen::Matrix3d R = Ry(heading) * Rx(0.4 * kDeg * std::sin(2 * M_PI * s / 53.0)) *
                              Rz(0.3 * kDeg * std::sin(2 * M_PI * s / 71.0));
    const Eigen::Vector3d bounce(0, 0.02 * std::sin(2 * M_PI * s / 13.0), 0);
    p.push_back(Pose(R, pos + bounce));
    // Advance in small sub-steps so the curve is smooth.
    const double ds = mpf * (1.0 + 0.1 * std::sin(2 * M_PI * i / 150.0 + ph3) - 0.1 * std::sin(ph3));
    const int sub = 10;
    for (int k = 0; k < sub; ++k) {
      // Curvature (1/m): gentle and zero-mean, |kappa| <= 0.009 (radius >= ~110 m).
      const double kappa = 0.006 * std::sin(2 * M_PI * s / 260.0 + ph1) +
                           0.003 * std::sin(2 * M_PI * s / 97.0 + ph2);
      heading += kappa * ds / sub;
      pos += ds / sub * Eigen::Vector3d(std::sin(heading), 0, std::cos(heading));
      s += ds / sub;
    }
  }
  return p;
}

StatusOr<Poses> MakeTrajectory(const std::string& name, int frames, std::uint64_t seed) {
  auto n = [&](int def) { return frames > 0 ? frames : def; };
  if (frames == 0 || frames == 1) {
    return InvalidArgumentError("trajectory '" + name + "': frames must be >= 2 (got " +
                                std::to_string(frames) + ")");
  }
  if (name == "still") return StillTrajectory(n(59), 2e-4, 0.01, seed);
  if (name == "rotate90") return Rotate90Trajectory(n(91));
  if (name == "forward") return ForwardTrajectory(n(91), 0.9);
  if (name == "sideways") return SidewaysTrajectory(n(91), 0.9);
  if (name == "free") return FreeTrajectory(n(121));
  if (name == "johansson6") {
    Poses p = Johansson6Trajectory();
    if (frames > 0 && frames < static_cast<int>(p.size())) p.resize(frames);
    return p;
  }
  if (name == "drive") return DriveTrajectory(n(551), 1.0, seed);
  // Issue 12.
  if (name == "town") return TownTrajectory(n(300), seed);
  if (name == "highway") return HighwayTrajectory(n(300), seed);
  if (name == "rover") return RoverTrajectory(n(300), seed);
  if (name == "rover_slip") return RoverSlipTrajectory(n(300), seed).T_world_cam;
  if (name == "handheld") return HandheldTrajectory(n(300), seed);
  return InvalidArgumentError(
      "unknown trajectory '" + name +
      "' (still rotate90 forward sideways free johansson6 drive town highway rover rover_slip handheld)");
}

double PathLength(const Poses& poses) {
  double d = 0;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    d += (poses[i].translation() - poses[i - 1].translation()).norm();
  }
  return d;
}

}  // namespace sim
}  // namespace vo
