// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Issue 12 scenario "handheld": EuRoC-like 6-DoF hand-held motion with fast,
// sudden rotations about every axis, in a lab-sized room.
#include <algorithm>
#include <cmath>

#include "sim/rng.h"
#include "sim/scene_util.h"
#include "vo/geometry/so3.h"
#include "vo/sim/trajectories.h"
#include "vo/sim/world.h"

namespace vo {
namespace sim {
namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kDt = 0.05;                  // 20 Hz
constexpr double kSemiX = 1.8, kSemiZ = 2.4;  // m, the loop's ellipse
constexpr double kCentreZ = 2.4;              // the loop goes round (0, 0, 2.4)
constexpr double kMaxRate = 4.5 * kDeg;       // rad per frame (90 deg/s)
constexpr double kFollow = 0.5;               // fraction of the attitude error removed per frame
constexpr double kAccel = 4.0;                // m/s^2 towards the target speed
constexpr double kWobble = 0.10;              // m, sideways and vertical
constexpr double kLookInwards = 35 * kDeg;    // the camera looks this much inside the loop

// Lab walls (see MakeLabWorld).
constexpr double kX0 = -4.5, kX1 = 4.5, kZ0 = -2.6, kZ1 = 7.4, kFloorY = 1.45, kCeilY = -2.05;


using internal::Rx;
using internal::Ry;
using internal::Rz;

}  // namespace

Poses HandheldTrajectory(int frames, std::uint64_t seed) {
  internal::Rng rng(seed * 32452843ULL + 11);
  // Wobble and tremor periods (wobble starts at 0: the first camera is at the
  // origin, on the ellipse).
  const double wx_period = rng.Uniform(4.0, 5.5), wy_period = rng.Uniform(3.5, 5.0);
  double tremor_f[3], tremor_p[3];
  for (int k = 0; k < 3; ++k) {
    tremor_f[k] = rng.Uniform(1.0, 2.0);
    tremor_p[k] = rng.Uniform(0, 2 * M_PI);
  }
  auto ellipse = [](double phi) {
    return Eigen::Vector3d(kSemiX * std::sin(phi), 0.0, kCentreZ - kSemiZ * std::cos(phi));
  };
  // Targets: speed (jumps every 1-3 s) and the attitude offsets (one axis
  // jumps every 1-2.5 s, in turn yaw, pitch, roll).
  double v = rng.Uniform(0.5, 1.5), v_target = v;
  int next_speed = static_cast<int>(std::lround(rng.Uniform(1.0, 3.0) / kDt));
  double yaw_off = 0, pitch_off = -5 * kDeg, roll_off = 0;
  int next_snap = static_cast<int>(std::lround(rng.Uniform(0.5, 1.5) / kDt)), snaps = 0;
  double phi = 0;
  auto target = [&](int i) {
    const double t = i * kDt;
    const Eigen::Vector3d d(kSemiX * std::cos(phi), 0.0, kSemiZ * std::sin(phi));  // dE/dphi
    const double heading = std::atan2(d.x(), d.z()) - kLookInwards;
    double tremor[3];
    for (int k = 0; k < 3; ++k)
      tremor[k] = 1.0 * kDeg * std::sin(2 * M_PI * tremor_f[k] * t + tremor_p[k]);
    return Eigen::Matrix3d(Ry(heading + yaw_off + tremor[0]) * Rx(pitch_off + tremor[1]) *
                           Rz(roll_off + tremor[2]));
  };
  Eigen::Matrix3d R = target(0);
  Poses p;
  for (int i = 0; i < frames; ++i) {
    const double t = i * kDt;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() =
        ellipse(phi) + Eigen::Vector3d(kWobble * std::sin(2 * M_PI * t / wx_period),
                                       kWobble * std::sin(2 * M_PI * t / wy_period), 0);
    p.push_back(T);
    // Speed: a new target now and then, reached at kAccel (a sudden push).
    if (i + 1 == next_speed) {
      v_target = rng.Uniform(0.5, 1.5);
      next_speed += static_cast<int>(std::lround(rng.Uniform(1.0, 3.0) / kDt));
    }
    v += std::clamp(v_target - v, -kAccel * kDt, kAccel * kDt);
    const double dphi_ds =
        1.0 / std::hypot(kSemiX * std::cos(phi), kSemiZ * std::sin(phi));  // rad per metre
    phi += v * kDt * dphi_ds;
    // Attitude: a jump of one target axis, large enough that the follower
    // saturates (an error of 12 deg or more asks for >= 6 deg per frame).
    if (i + 1 == next_snap) {
      const int axis = snaps++ % 3;
      if (axis == 0) {
        yaw_off = (yaw_off > 0 ? -1.0 : 1.0) * rng.Uniform(20, 45) * kDeg;
      } else if (axis == 1) {
        pitch_off =
            pitch_off > -10 * kDeg ? rng.Uniform(-30, -12) * kDeg : rng.Uniform(0, 15) * kDeg;
      } else {
        roll_off = (roll_off > 0 ? -1.0 : 1.0) * rng.Uniform(10, 25) * kDeg;
      }
      next_snap += static_cast<int>(std::lround(rng.Uniform(1.0, 2.5) / kDt));
    }
    // The hand follows: half the error per frame, at most kMaxRate.
    Eigen::Vector3d w = kFollow * LogSO3(R.transpose() * target(i + 1));
    if (w.norm() > kMaxRate) w *= kMaxRate / w.norm();
    R = R * ExpSO3(w);
  }
  return p;
}

World MakeLabWorld(std::uint64_t seed) {
  using internal::MakeQuad;
  World w(seed, 6, 1024);
  internal::Rng rng(seed + 83);
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Z = Eigen::Vector3d::UnitZ(), UP(0, -1, 0);
  const double tpm = 200;  // ~1 texel per pixel at 2.3 m for fx = 458
  const double height = kFloorY - kCeilY;
  auto off = [&] { return Eigen::Vector2d(rng.Uniform(0, 1024), rng.Uniform(0, 1024)); };
  w.AddQuad(MakeQuad({kX0, kFloorY, kZ0}, X, Z, kX1 - kX0, kZ1 - kZ0, 0, tpm, off(), 0.85));
  w.AddQuad(MakeQuad({kX0, kCeilY, kZ0}, X, Z, kX1 - kX0, kZ1 - kZ0, 1, tpm, off(), 1.1));
  w.AddQuad(MakeQuad({kX0, kFloorY, kZ1}, X, UP, kX1 - kX0, height, 2, tpm, off()));
  w.AddQuad(MakeQuad({kX0, kFloorY, kZ0}, X, UP, kX1 - kX0, height, 3, tpm, off()));
  w.AddQuad(MakeQuad({kX0, kFloorY, kZ0}, Z, UP, kZ1 - kZ0, height, 4, tpm, off()));
  w.AddQuad(MakeQuad({kX1, kFloorY, kZ0}, Z, UP, kZ1 - kZ0, height, 5, tpm, off()));
  // Walls as (origin at floor level, direction along the wall, inward normal).
  struct Wall {
    Eigen::Vector3d o, along, in;
    double len;
  };
  const Wall walls[4] = {{{kX0, kFloorY, kZ1}, X, -Z, kX1 - kX0},
                         {{kX0, kFloorY, kZ0}, X, Z, kX1 - kX0},
                         {{kX0, kFloorY, kZ0}, Z, X, kZ1 - kZ0},
                         {{kX1, kFloorY, kZ0}, Z, -X, kZ1 - kZ0}};
  for (const Wall& wall : walls) {
    // Posters 2-5 cm in front of the wall (each at its own distance, so that
    // overlapping ones do not z-fight), 0.3-1.5 m, 0.9-2.8 m above the floor.
    const int posters = 4 + rng.UniformInt(5);
    for (int k = 0; k < posters; ++k) {
      const double pw = rng.Uniform(0.3, 1.5), ph = rng.Uniform(0.3, 1.2);
      const double along = rng.Uniform(0.2, wall.len - pw - 0.2);
      const double up = rng.Uniform(0.9, std::max(0.95, 2.8 - ph));
      w.AddQuad(MakeQuad(wall.o + along * wall.along + up * UP + (0.02 + 0.004 * k) * wall.in,
                         wall.along, UP, pw, ph, rng.UniformInt(6), rng.Uniform(250, 450), off(),
                         rng.Uniform(0.6, 1.4)));
    }
    // Furniture against the wall: 0.3-0.9 m deep, so >= 1.3 m from the loop.
    const int pieces = 3 + rng.UniformInt(3);
    for (int k = 0; k < pieces; ++k) {
      const double bw = rng.Uniform(0.5, 2.0), bd = rng.Uniform(0.3, 0.9),
                   bh = rng.Uniform(0.5, 2.0);
      const double along = rng.Uniform(0.5 * bw + 0.1, wall.len - 0.5 * bw - 0.1);
      const Eigen::Vector3d c = wall.o + along * wall.along + (0.5 * bd + 0.05) * wall.in;
      // Box x along the wall: yaw so that the box's x axis is `along`.
      const double yaw = std::atan2(-wall.along.z(), wall.along.x());
      w.AddBox(c.x(), c.z(), kFloorY, bw, bh, bd, yaw, rng.UniformInt(6), 250);
    }
  }
  // Floor mats (each at its own height), and the column inside the loop (its
  // faces >= 0.9 m from it; 1 cm short of the ceiling, no coplanar top).
  for (int k = 0; k < 5; ++k) {
    const double mw = rng.Uniform(0.8, 2.0), md = rng.Uniform(0.8, 2.0);
    w.AddQuad(MakeQuad({rng.Uniform(kX0 + 0.2, kX1 - 0.2 - mw), kFloorY - 0.005 - 0.003 * k,
                        rng.Uniform(kZ0 + 0.2, kZ1 - 0.2 - md)},
                       X, Z, mw, md, rng.UniformInt(6), 300, off(), rng.Uniform(0.6, 1.3)));
  }
  w.AddBox(0.0, kCentreZ, kFloorY, 0.8, height - 0.01, 0.8, 0.0, 4, 400);
  return w;
}

}  // namespace sim
}  // namespace vo
