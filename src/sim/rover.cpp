// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Issue 12 scenario "rover": a slow Mars-rover-like drive over rough, rocky
// ground with point turns (MER drives this way: a few metres, a turn in place,
// a few metres), seen by a navcam looking forward and down.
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
constexpr double kCameraTilt = 20 * kDeg;  // navcam pitched down
constexpr double kCameraLever = 0.3;       // m, camera ahead of the turning centre
constexpr double kGroundY = 1.4;           // m, ground below the camera (y down)
constexpr double kTurnOdometer = 0.35;     // m of "rough ground" per radian of point turn
constexpr double kStuckCommandedStep = 0.08;  // m per frame the wheels say while stuck


// A sum of two sinusoids in odometer distance, amplitude a1 + a2 < 3 deg.
struct Bumps {
  double a1, l1, p1, a2, l2, p2;
  double operator()(double s) const {
    return a1 * std::sin(2 * M_PI * s / l1 + p1) + a2 * std::sin(2 * M_PI * s / l2 + p2);
  }
};

using internal::Rx;
using internal::Ry;
using internal::Rz;

}  // namespace

namespace {

// One frame of the plan: forward distance of the turning centre and yaw
// change (a point turn has distance 0); stuck: the wheels turn, the rover
// does not move (ds = dyaw = 0).
struct RoverStep {
  double ds = 0, dyaw = 0;
  bool stuck = false;
};

struct RoverTerrain {
  Bumps pitch, roll;
  double bounce_l, bounce_p;
};

// Rough ground as seen by the body: the fastest term changes the attitude
// by up to a1 * 2 pi / l1 * 9 cm = 0.8 deg per frame, both terms together
// by up to ~1.1 deg.
RoverTerrain DrawTerrain(internal::Rng& rng) {
  RoverTerrain t;
  t.pitch = {rng.Uniform(1.3, 1.7) * kDeg,  rng.Uniform(1.2, 1.6), rng.Uniform(0, 2 * M_PI),
             rng.Uniform(1.0, 1.25) * kDeg, rng.Uniform(2.2, 3.0), rng.Uniform(0, 2 * M_PI)};
  t.roll = {rng.Uniform(1.3, 1.7) * kDeg,  rng.Uniform(1.3, 1.8), rng.Uniform(0, 2 * M_PI),
            rng.Uniform(1.0, 1.25) * kDeg, rng.Uniform(2.6, 3.4), rng.Uniform(0, 2 * M_PI)};
  t.bounce_l = rng.Uniform(2.0, 2.6);
  t.bounce_p = rng.Uniform(0, 2 * M_PI);
  return t;
}

std::vector<RoverStep> DrawPlan(int frames, internal::Rng& rng) {
  std::vector<RoverStep> plan;
  while (static_cast<int>(plan.size()) < frames) {
    // Drive 2-5 m at 6-9 cm per frame on a gentle arc (|curvature| <= 0.04).
    const double len = rng.Uniform(2.0, 5.0), step = rng.Uniform(0.06, 0.09);
    const double kappa = rng.Uniform(-0.04, 0.04);
    const int n = std::max(1, static_cast<int>(std::lround(len / step)));
    for (int k = 0; k < n; ++k) plan.push_back({step, step * kappa, false});
    // Turn in place by 30-90 deg in n frames of 5-10 deg.
    const double angle = rng.Uniform(30.0, 90.0);
    const int n_min = static_cast<int>(std::ceil(angle / 10.0));
    const int n_max = static_cast<int>(std::floor(angle / 5.0));
    const int nt = n_min + rng.UniformInt(n_max - n_min + 1);
    const double sign = rng.Uniform() < 0.5 ? -1.0 : 1.0;
    for (int k = 0; k < nt; ++k) plan.push_back({0.0, sign * angle * kDeg / nt, false});
  }
  return plan;
}

Eigen::Isometry3d BodyToCamera() {
  Eigen::Isometry3d T_body_cam = Eigen::Isometry3d::Identity();
  T_body_cam.linear() = Rx(-kCameraTilt);  // optical axis below the horizon
  T_body_cam.translation() = Eigen::Vector3d(0, 0, kCameraLever);
  return T_body_cam;
}

// The body poses along the plan (frame i before step i is applied) and the
// odometer (distance plus turning) at each.
void IntegratePlan(const std::vector<RoverStep>& plan, const RoverTerrain& g, int frames,
                   Poses* T_world_body, std::vector<double>* odometer) {
  double x = 0, z = 0, heading = 0, odo = 0;
  for (int i = 0; i < frames; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Ry(heading) * Rx(g.pitch(odo)) * Rz(g.roll(odo));
    T.translation() = Eigen::Vector3d(x, 0.02 * std::sin(2 * M_PI * odo / g.bounce_l + g.bounce_p), z);
    T_world_body->push_back(T);
    odometer->push_back(odo);
    const RoverStep& st = plan[static_cast<std::size_t>(i)];
    const double mid = heading + 0.5 * st.dyaw;
    x += st.ds * std::sin(mid);
    z += st.ds * std::cos(mid);
    heading += st.dyaw;
    odo += st.ds + kTurnOdometer * std::abs(st.dyaw);
  }
}

// Camera poses with the world origin at the first camera (levelled:
// gravity along +y).
Poses CameraPoses(const Poses& T_world_body) {
  const Eigen::Isometry3d T_body_cam = BodyToCamera();
  Poses p;
  for (const auto& T : T_world_body) p.push_back(T * T_body_cam);
  if (p.empty()) return p;
  const Eigen::Vector3d t0 = p.front().translation();
  for (auto& T : p) T.translation() -= t0;
  return p;
}

// Issue 15: a stuck stretch (the wheels turn, the rover does not move) of
// frames / 15 frames (5-20), starting at the first driving frame after a
// third of the run.
void InsertStuckStretch(int frames, std::vector<RoverStep>* plan) {
  const int n = std::max(5, std::min(20, frames / 15));
  std::size_t at = static_cast<std::size_t>(frames / 3);
  while (at < plan->size() && (*plan)[at].ds == 0.0) ++at;
  plan->insert(plan->begin() + static_cast<std::ptrdiff_t>(std::min(at, plan->size())),
               static_cast<std::size_t>(n), RoverStep{0.0, 0.0, true});
}

}  // namespace

Poses RoverTrajectory(int frames, std::uint64_t seed) {
  internal::Rng rng(seed * 15485863ULL + 3);
  const RoverTerrain terrain = DrawTerrain(rng);
  const std::vector<RoverStep> plan = DrawPlan(frames, rng);
  Poses body;
  std::vector<double> odo;
  IntegratePlan(plan, terrain, frames, &body, &odo);
  return CameraPoses(body);
}

RoverSlipDrive RoverSlipTrajectory(int frames, std::uint64_t seed) {
  if (frames < 1) return {};
  internal::Rng rng(seed * 15485863ULL + 3);
  const RoverTerrain terrain = DrawTerrain(rng);
  std::vector<RoverStep> plan = DrawPlan(frames, rng);
  InsertStuckStretch(frames, &plan);
  RoverSlipDrive d;
  Poses body;
  std::vector<double> odo;
  IntegratePlan(plan, terrain, frames, &body, &odo);
  d.T_world_cam = CameraPoses(body);
  d.T_platform_cam = BodyToCamera();
  // The dead reckoning, from its own draws (the truth above does not depend
  // on them). Slip s = 1 - v_true / v_wheel along the odometer, 15-40 %
  // (mean 27.5 %): wheel distance ds / (1 - s); stuck: the commanded step.
  // Heading from a gyro with a bias of 0.01-0.02 deg per frame (sign random)
  // and 0.005 deg of noise per frame; pitch and roll from the IMU's gravity
  // vector (true); no vertical motion (planar dead reckoning).
  internal::Rng prng(seed * 2654435761ULL + 17);
  const double l1 = prng.Uniform(3.0, 5.0), p1 = prng.Uniform(0, 2 * M_PI);
  const double l2 = prng.Uniform(1.5, 2.5), p2 = prng.Uniform(0, 2 * M_PI);
  auto slip = [&](double s) {
    return 0.275 + 0.125 * (0.6 * std::sin(2 * M_PI * s / l1 + p1) +
                            0.4 * std::sin(2 * M_PI * s / l2 + p2));
  };
  const double bias = (prng.Uniform() < 0.5 ? -1 : 1) * prng.Uniform(0.01, 0.02) * kDeg;
  double x = 0, z = 0, heading = 0;
  Poses raw;
  d.slip.assign(static_cast<std::size_t>(frames), 0.0);
  for (int i = 0; i < frames; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const double o = odo[static_cast<std::size_t>(i)];
    T.linear() = Ry(heading) * Rx(terrain.pitch(o)) * Rz(terrain.roll(o));
    T.translation() = Eigen::Vector3d(x, 0, z);
    raw.push_back(T);
    const RoverStep& st = plan[static_cast<std::size_t>(i)];
    double ds_wheel = 0;
    if (st.stuck) {
      ds_wheel = kStuckCommandedStep;
      if (i + 1 < frames) d.slip[static_cast<std::size_t>(i + 1)] = 1.0;
      if (d.stuck_first < 0) d.stuck_first = i + 1;
      d.stuck_last = i + 1;
    } else if (st.ds > 0) {
      const double s = slip(o);
      ds_wheel = st.ds / (1 - s);
      if (i + 1 < frames) d.slip[static_cast<std::size_t>(i + 1)] = s;
    }
    const double dyaw = st.dyaw + bias + 0.005 * kDeg * prng.Gaussian();
    const double mid = heading + 0.5 * dyaw;
    x += ds_wheel * std::sin(mid);
    z += ds_wheel * std::cos(mid);
    heading += dyaw;
  }
  if (d.stuck_last >= frames) d.stuck_last = frames - 1;
  const Eigen::Isometry3d P0_inv = raw.front().inverse();
  for (const auto& T : raw) d.T_start_platform.push_back(P0_inv * T);
  return d;
}

World MakeRoverWorld(const std::vector<Eigen::Isometry3d>& path, std::uint64_t seed) {
  using internal::MakeQuad;
  // Textures 0-3: regolith, 4-5: rock.
  World w(seed, 6, 1024);
  internal::Rng rng(seed + 71);
  w.set_sky(0.8f);
  // Path points every ~0.5 m (horizontal) for distance tests.
  std::vector<Eigen::Vector2d> pts;
  for (const auto& T : path) {
    const Eigen::Vector2d q(T.translation().x(), T.translation().z());
    if (pts.empty() || (q - pts.back()).norm() > 0.5) pts.push_back(q);
  }
  if (pts.empty()) pts.push_back({0, 0});
  auto dist_to_path = [&](const Eigen::Vector2d& q) {
    double d = 1e30;
    for (const auto& a : pts) d = std::min(d, (q - a).norm());
    return d;
  };
  Eigen::Vector2d lo = pts.front(), hi = pts.front();
  for (const auto& q : pts) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const Eigen::Vector2d centre = 0.5 * (lo + hi);

  // Base plane: flat 10 m tiles 8 cm below the terrain within 90 m, world
  // texture coordinates (no seams). It shows through the cracks between the
  // tilted tiles as small ledges and carries the far field.
  const double base = 10.0, base_tpm = 40;
  for (int ix = static_cast<int>(std::floor((lo.x() - 90) / base));
       ix <= static_cast<int>(std::floor((hi.x() + 90) / base)); ++ix) {
    for (int iz = static_cast<int>(std::floor((lo.y() - 90) / base));
         iz <= static_cast<int>(std::floor((hi.y() + 90) / base)); ++iz) {
      const Eigen::Vector2d c((ix + 0.5) * base, (iz + 0.5) * base);
      if (dist_to_path(c) > 90 + base) continue;
      w.AddQuad(MakeQuad({ix * base, kGroundY + 0.08, iz * base}, Eigen::Vector3d::UnitX(),
                         Eigen::Vector3d::UnitZ(), base, base, 0, base_tpm,
                         {ix * base * base_tpm, iz * base * base_tpm}, 0.9));
    }
  }
  // Terrain: 2.5 m tiles (6 % overlap) within 30 m of the path, each tilted by
  // up to 2 deg and raised by +-2 cm, with its own texture and brightness;
  // their edges stay above the base plane (2 + 1.33 * 2.65 * tan 2 deg < 8 cm).
  const double tile = 2.5, size = 2.65, terrain_tpm = 400;  // ~1.5 texels per pixel at 3 m
  for (int ix = static_cast<int>(std::floor((lo.x() - 30) / tile));
       ix <= static_cast<int>(std::floor((hi.x() + 30) / tile)); ++ix) {
    for (int iz = static_cast<int>(std::floor((lo.y() - 30) / tile));
         iz <= static_cast<int>(std::floor((hi.y() + 30) / tile)); ++iz) {
      const Eigen::Vector2d c((ix + 0.5) * tile, (iz + 0.5) * tile);
      const double ax = rng.Uniform(-2, 2) * kDeg, az = rng.Uniform(-2, 2) * kDeg;
      const double dy = rng.Uniform(-0.02, 0.02);
      const int tex = rng.UniformInt(4);
      const Eigen::Vector2d off(rng.Uniform(0, 1024), rng.Uniform(0, 1024));
      const double albedo = rng.Uniform(0.9, 1.05);
      if (dist_to_path(c) > 30) continue;
      const Eigen::Matrix3d R = Rx(ax) * Rz(az);
      const Eigen::Vector3d u = R * Eigen::Vector3d::UnitX(), v = R * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d o = Eigen::Vector3d(c.x(), kGroundY + dy, c.y()) - 0.5 * size * (u + v);
      w.AddQuad(MakeQuad(o, u, v, size, size, tex, terrain_tpm, off, albedo));
    }
  }
  // Rocks within 25 m of the path, 0.3 per m^2 within 10 m and 0.1 beyond:
  // widths 0.1-1 m, mostly small (w = 0.1 * 10^(u^2)), partly buried, none
  // within 0.5 m + width of the camera path (1.5 m + width for rocks over
  // 0.3 m: the rover drives around them).
  const double area = (hi.x() - lo.x() + 50) * (hi.y() - lo.y() + 50);
  const int candidates = static_cast<int>(0.3 * area);
  for (int k = 0; k < candidates; ++k) {
    const Eigen::Vector2d c(rng.Uniform(lo.x() - 25, hi.x() + 25),
                            rng.Uniform(lo.y() - 25, hi.y() + 25));
    const double u = rng.Uniform(), keep = rng.Uniform();
    const double wid = 0.1 * std::pow(10.0, u * u);
    const double hgt = wid * rng.Uniform(0.4, 0.8), dep = wid * rng.Uniform(0.6, 1.2);
    const double sink = wid * rng.Uniform(0.05, 0.2), yaw = rng.Uniform(0, M_PI);
    const int tex = 4 + rng.UniformInt(2);
    const double d = dist_to_path(c);
    if (d > 25 || (d > 10 && keep > 1.0 / 3) || d < (wid > 0.3 ? 1.5 : 0.5) + wid) continue;
    w.AddBox(c.x(), c.y(), kGroundY + sink, wid, hgt + sink, dep, yaw, tex, 500);
  }
  // Outcrops: 6-9 large blocks at 8-40 m from the path's centre, >= 4 m from
  // the path.
  const int outcrops = 6 + rng.UniformInt(4);
  for (int k = 0, tries = 0; k < outcrops && tries < 200; ++tries) {
    const double r = rng.Uniform(8, 40), a = rng.Uniform(0, 2 * M_PI);
    const Eigen::Vector2d c = centre + r * Eigen::Vector2d(std::sin(a), std::cos(a));
    const double wid = rng.Uniform(2, 6), hgt = rng.Uniform(1, 3), dep = rng.Uniform(2, 6);
    if (dist_to_path(c) < 4 + 0.75 * std::max(wid, dep)) continue;
    w.AddBox(c.x(), c.y(), kGroundY + 0.2, wid, hgt + 0.2, dep, rng.Uniform(0, M_PI),
             4 + rng.UniformInt(2), 80);
    ++k;
  }
  // Ridges: a closed ring of 16 walls at 70-90 m (the horizon of a crater).
  std::vector<Eigen::Vector2d> ring;
  for (int k = 0; k < 16; ++k) {
    const double a = 2 * M_PI * k / 16, r = rng.Uniform(70, 90);
    ring.push_back(centre + r * Eigen::Vector2d(std::sin(a), std::cos(a)));
  }
  for (int k = 0; k < 16; ++k) {
    const Eigen::Vector2d a = ring[k], b = ring[(k + 1) % 16];
    const double len = (b - a).norm();
    w.AddQuad(MakeQuad(internal::To3(a, kGroundY + 0.1), internal::Horizontal3((b - a) / len),
                       {0, -1, 0}, len, rng.Uniform(8, 20), rng.UniformInt(4), 20,
                       {rng.Uniform(0, 1024), rng.Uniform(0, 1024)}, rng.Uniform(0.75, 0.95)));
  }
  return w;
}

}  // namespace sim
}  // namespace vo
