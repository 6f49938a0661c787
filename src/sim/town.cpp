// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Issue 12 scenario "town": a block-to-block drive with sharp corners, a stop
// and a start, in a street canyon that follows the corners.
#include <algorithm>
#include <cmath>
#include <set>

#include "sim/rng.h"
#include "sim/scene_util.h"
#include "vo/sim/trajectories.h"
#include "vo/sim/world.h"

namespace vo {
namespace sim {
namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kDt = 0.1;                      // 10 Hz
constexpr double kAccel = 3.0;                   // m/s^2, braking and starting
constexpr double kPitchPerAccel = 0.15 * kDeg;   // rad per m/s^2 (nose up when accelerating)
constexpr double kRollPerLateral = 0.12 * kDeg;  // rad per m/s^2 (body rolls outwards)
constexpr double kSuspensionTau = 0.15;          // s, lag of pitch and roll

// One frame of the plan: distance travelled and yaw turned between this frame
// and the next (a constant-curvature arc), and the longitudinal acceleration.
struct Step {
  double ds = 0;
  double dyaw = 0;
  double accel = 0;
};

}  // namespace

Poses TownTrajectory(int frames, std::uint64_t seed) {
  internal::Rng rng(seed * 7919ULL + 101);
  const double cruise = rng.Uniform(8.5, 10.0);  // m/s
  const double bounce_phase = rng.Uniform(0, 2 * M_PI);
  std::vector<Step> plan;
  double v = cruise;
  auto straight = [&](double metres) {
    const int n = std::max(1, static_cast<int>(std::lround(metres / (v * kDt))));
    for (int k = 0; k < n; ++k) plan.push_back({v * kDt, 0.0, 0.0});
  };
  // A 90 deg corner in n equal frames: the curvature is on for exactly n
  // frames (4.1-4.7 deg/frame for n = 19..22; radius v dt n / (pi/2)).
  auto corner = [&](int dir) {
    const int n = 19 + rng.UniformInt(4);
    for (int k = 0; k < n; ++k) plan.push_back({v * kDt, dir * 0.5 * M_PI / n, 0.0});
  };
  auto stop = [&](int hold) {
    while (v > 0) {
      const double vn = std::max(0.0, v - kAccel * kDt);
      plan.push_back({0.5 * (v + vn) * kDt, 0.0, (vn - v) / kDt});
      v = vn;
    }
    for (int k = 0; k < hold; ++k) plan.push_back({0.0, 0.0, 0.0});
    while (v < cruise) {
      const double vn = std::min(cruise, v + kAccel * kDt);
      plan.push_back({0.5 * (v + vn) * kDt, 0.0, (vn - v) / kDt});
      v = vn;
    }
  };
  // Worst case to the end of the third corner: 41 + 22 + 41 + 22 + 16 + 29 +
  // 40 + 29 + 16 + 22 = 278 frames < 300.
  int dir = rng.Uniform() < 0.5 ? -1 : 1;
  straight(rng.Uniform(20, 35));
  corner(dir);
  dir = -dir;
  straight(rng.Uniform(20, 35));
  corner(dir);
  dir = -dir;
  straight(rng.Uniform(8, 14));
  stop(20 + rng.UniformInt(21));  // at the lights before the third corner
  straight(rng.Uniform(8, 14));
  corner(dir);
  dir = -dir;
  for (int block = 0; static_cast<int>(plan.size()) < frames; ++block) {
    if (block % 3 == 2) {
      straight(rng.Uniform(8, 14));
      stop(20 + rng.UniformInt(21));
      straight(rng.Uniform(8, 14));
    } else {
      straight(rng.Uniform(20, 35));
    }
    corner(dir);
    dir = -dir;
  }

  const double alpha = 1.0 - std::exp(-kDt / kSuspensionTau);
  Poses p;
  double x = 0, z = 0, heading = 0, s = 0, pitch = 0, roll = 0;
  for (int i = 0; i < frames; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                 Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                 Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const double bounce =
        0.01 * (std::sin(2 * M_PI * s / 11.0 + bounce_phase) - std::sin(bounce_phase));
    T.translation() = Eigen::Vector3d(x, bounce, z);
    p.push_back(T);
    const Step& st = plan[static_cast<std::size_t>(i)];
    // Exact arc of the frame: chord of length 2 R sin(dyaw / 2) at half the
    // yaw change (R = ds / dyaw).
    const double chord =
        std::abs(st.dyaw) > 1e-12 ? 2.0 * st.ds / st.dyaw * std::sin(0.5 * st.dyaw) : st.ds;
    const double mid = heading + 0.5 * st.dyaw;
    x += chord * std::sin(mid);
    z += chord * std::cos(mid);
    heading += st.dyaw;
    s += st.ds;
    // Suspension: pitch from the longitudinal, roll from the lateral
    // acceleration (v^2 kappa = v * yaw rate), first-order lag that comes to
    // rest within 0.01 deg: a car standing at the lights is still, not
    // creeping by micro-radians (which a noise-free render would show as one
    // image changing in a few pixels while the other does not).
    const double speed = st.ds / kDt;
    const double lateral = speed * st.dyaw / kDt;  // m/s^2, > 0 turning right
    auto settle = [&](double* angle, double target) {
      *angle += alpha * (target - *angle);
      if (std::abs(target - *angle) < 0.01 * kDeg) *angle = target;
    };
    settle(&pitch, kPitchPerAccel * st.accel);
    settle(&roll, -kRollPerLateral * lateral);
  }
  return p;
}

World MakeTownWorld(const std::vector<Eigen::Isometry3d>& path, std::uint64_t seed) {
  using internal::Lateral;
  using internal::MakeQuad;
  using internal::To3;
  World w(seed, 6, 1024);
  internal::Rng rng(seed + 43);
  const double ground_y = 1.65;  // KITTI camera height
  const Eigen::Vector3d UP(0, -1, 0);
  const internal::Polyline line(path, 20.0, 80.0);
  const double L = line.length();
  auto heading = [&](double s) {
    const Eigen::Vector2d t = line.Tangent(s);
    return std::atan2(t.x(), t.y());
  };
  auto angle_between = [](double a, double b) { return std::abs(std::remainder(a - b, 2 * M_PI)); };
  // Largest curvature towards `side` (+1 right, -1 left) over [s0, s1].
  auto inside_curvature = [&](double s0, double s1, int side) {
    double k = 0;
    for (double s = s0; s <= s1 + 1e-9; s += 0.5) k = std::max(k, side * line.Curvature(s, 2.0));
    return k;
  };
  auto max_curvature = [&](double s0, double s1) {
    return std::max(inside_curvature(s0, s1, 1), inside_curvature(s0, s1, -1));
  };

  const double facade_tpm = 60, ground_tpm = 80, box_tpm = 120;
  // Facades, buildings of 8-20 m on both sides. Around a corner a building
  // ends where the street has turned 15 deg, so the outside of a corner is a
  // polygon of short facades (chord sagitta < 0.25 m at 25 m radius) and the
  // inside one too; inside a corner a facade offset beyond the radius would
  // fold back across the road, so it stays 3 m short of the corner's centre.
  for (int side = -1; side <= 1; side += 2) {
    double s = 0.0, prev_off = -1, prev_h = 0;
    while (s < L) {
      double s1 = std::min(L, s + rng.Uniform(8, 20));
      const double h0 = heading(s);
      for (double x = s + 1.0; x < s1; x += 0.5) {
        if (angle_between(heading(x), h0) > 15 * kDeg) {
          s1 = x;
          break;
        }
      }
      double off = rng.Uniform(6.0, 10.0);
      const double k_in = inside_curvature(s, s1, side);
      if (k_in > 1e-3) off = std::max(4.8, std::min(off, 1.0 / k_in - 3.0));
      const double h = rng.Uniform(6.0, 18.0);
      const int tex = rng.UniformInt(4);  // textures 0-3 for facades
      const Eigen::Vector2d pa = line.Point(s), ta = line.Tangent(s);
      const Eigen::Vector2d a = pa + side * off * Lateral(ta);
      const Eigen::Vector2d b = line.Point(s1) + side * off * Lateral(line.Tangent(s1));
      const double wlen = (b - a).norm();
      if (wlen > 0.3) {
        const Eigen::Vector2d u = (b - a) / wlen;
        w.AddQuad(MakeQuad(To3(a, ground_y), Eigen::Vector3d(u.x(), 0, u.y()), UP, wlen + 0.3, h,
                           tex, facade_tpm, {rng.Uniform(0, 1024), rng.Uniform(0, 1024)},
                           rng.Uniform(0.8, 1.2)));
      }
      if (prev_off > 0) {
        // Side wall joining the previous building's end to this one's start.
        const Eigen::Vector2d c0 = pa + side * prev_off * Lateral(ta);
        const Eigen::Vector2d c1 = pa + side * off * Lateral(ta);
        const double d = (c1 - c0).norm();
        if (d > 0.05) {
          const Eigen::Vector2d u = (c1 - c0) / d;
          w.AddQuad(MakeQuad(To3(c0, ground_y), Eigen::Vector3d(u.x(), 0, u.y()), UP, d,
                             off < prev_off ? h : prev_h, tex, facade_tpm,
                             {rng.Uniform(0, 1024), rng.Uniform(0, 1024)}, 0.75));
        }
      }
      prev_off = off;
      prev_h = h;
      s = s1;
    }
  }
  // Ground: world-aligned 16 m tiles within 30 m of the path, texture in world
  // coordinates (continuous across tiles).
  internal::AddGroundTiles(line, 4.0, 30.0, 16.0, ground_y, 4, ground_tpm, 0.8, &w);
  // Parked boxes ("cars", 1.8 m wide) 3.2-3.8 m from the path and posts
  // (lamp posts, signs) at 5.0-5.5 m, on straight stretches only (nobody parks in a corner).
  for (double s = 10; s < L; s += rng.Uniform(10, 25)) {
    const Eigen::Vector2d p = line.Point(s), t = line.Tangent(s);
    const int side = rng.Uniform() < 0.5 ? -1 : 1;
    const double off = rng.Uniform(3.2, 3.8), len = rng.Uniform(3.8, 4.6);
    const double hgt = rng.Uniform(1.3, 1.7);
    if (max_curvature(s - 8, s + 8) > 0.01) continue;
    const Eigen::Vector2d c = p + side * off * Lateral(t);
    w.AddBox(c.x(), c.y(), ground_y, 1.8, hgt, len, std::atan2(t.x(), t.y()), 5, box_tpm);
  }
  for (int side = -1; side <= 1; side += 2) {
    for (double s = rng.Uniform(5, 20); s < L; s += rng.Uniform(15, 30)) {
      const Eigen::Vector2d p = line.Point(s), t = line.Tangent(s);
      const double off = rng.Uniform(5.0, 5.5), hgt = rng.Uniform(3.0, 5.0);
      if (max_curvature(s - 4, s + 4) > 0.01) continue;
      const Eigen::Vector2d c = p + side * off * Lateral(t);
      w.AddBox(c.x(), c.y(), ground_y, 0.25, hgt, 0.25, std::atan2(t.x(), t.y()), rng.UniformInt(4),
               box_tpm);
    }
  }
  return w;
}

}  // namespace sim
}  // namespace vo
