// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include <algorithm>
#include <cmath>
#include <set>

#include "sim/rng.h"
#include "sim/scene_util.h"
#include "vo/sim/trajectories.h"
#include "vo/sim/world.h"

namespace vo {
namespace sim {
using internal::MakeQuad;

World MakeRoomWorld(std::uint64_t seed) {
  World w(seed, 6, 1024);
  internal::Rng rng(seed + 17);
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Z = Eigen::Vector3d::UnitZ(), UP(0, -1, 0);
  const double x0 = -4, x1 = 4, floor_y = 1.2, ceil_y = -1.8, z0 = -5, z1 = 6;
  const double tpm = 250;  // ~1 texel per pixel at 2 m for fx = 500
  auto off = [&] { return Eigen::Vector2d(rng.Uniform(0, 1024), rng.Uniform(0, 1024)); };
  w.AddQuad(MakeQuad({x0, floor_y, z0}, X, Z, x1 - x0, z1 - z0, 0, tpm, off(), 0.9));     // floor
  w.AddQuad(MakeQuad({x0, ceil_y, z0}, X, Z, x1 - x0, z1 - z0, 1, tpm, off(), 1.1));      // ceiling
  w.AddQuad(MakeQuad({x0, floor_y, z1}, X, UP, x1 - x0, floor_y - ceil_y, 2, tpm, off())); // front
  w.AddQuad(MakeQuad({x0, floor_y, z0}, X, UP, x1 - x0, floor_y - ceil_y, 3, tpm, off())); // back
  w.AddQuad(MakeQuad({x0, floor_y, z0}, Z, UP, z1 - z0, floor_y - ceil_y, 4, tpm, off())); // left
  w.AddQuad(MakeQuad({x1, floor_y, z0}, Z, UP, z1 - z0, floor_y - ceil_y, 5, tpm, off())); // right
  // Boxes at several depths, clear of the camera paths (|x| < 1, z < 1.2).
  w.AddBox(-1.6, 3.0, floor_y, 0.8, 1.0, 0.8, 0.2, 3, tpm);
  w.AddBox(1.5, 4.0, floor_y, 1.0, 1.6, 0.6, 0.3, 4, tpm);
  w.AddBox(0.2, 5.0, floor_y, 1.2, 0.7, 0.6, -0.1, 5, tpm);
  w.AddBox(-2.6, 1.6, floor_y, 0.6, 1.4, 0.6, 0.5, 2, tpm);
  w.AddBox(2.8, 2.2, floor_y, 0.7, 2.0, 0.7, -0.4, 1, tpm);
  w.AddBox(-0.5, 2.4, floor_y, 0.5, 0.5, 0.5, 0.7, 0, tpm);
  w.AddBox(3.0, -2.0, floor_y, 1.0, 1.2, 1.0, 0.1, 2, tpm);
  w.AddBox(-3.0, -3.0, floor_y, 0.8, 0.9, 1.2, 0.0, 5, tpm);
  return w;
}

World MakeStreetWorld(const std::vector<Eigen::Isometry3d>& path, std::uint64_t seed) {
  World w(seed, 6, 1024);
  internal::Rng rng(seed + 29);
  const double ground_y = 1.65;  // KITTI camera height
  const Eigen::Vector3d UP(0, -1, 0);
  // Horizontal polyline of the path, extended 20 m before and 80 m after.
  const internal::Polyline line(path, 20.0, 80.0);
  const double arc_end = line.length();
  using internal::Lateral;  // camera +x of a tangent
  using internal::To3;

  const double facade_tpm = 60, ground_tpm = 80, box_tpm = 120;
  // Facades: buildings of 8-20 m along the path on both sides.
  for (int side = -1; side <= 1; side += 2) {
    double s = 0.0;
    double prev_off = -1, prev_h = 0;
    while (s < arc_end) {
      const double len = rng.Uniform(8, 20);
      const double s1 = std::min(arc_end, s + len);
      const double off = rng.Uniform(6.0, 10.0);
      const double h = rng.Uniform(6.0, 18.0);
      const int tex = rng.UniformInt(4);  // textures 0-3 for facades
      Eigen::Vector2d pa, ta, pb, tb;
      line.At(s, &pa, &ta);
      line.At(s1, &pb, &tb);
      const Eigen::Vector2d a = pa + side * off * Lateral(ta);
      const Eigen::Vector2d b = pb + side * off * Lateral(tb);
      const double wlen = (b - a).norm();
      if (wlen > 0.5) {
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
          const double hh = off < prev_off ? h : prev_h;
          w.AddQuad(MakeQuad(To3(c0, ground_y), Eigen::Vector3d(u.x(), 0, u.y()), UP, d, hh, tex,
                             facade_tpm, {rng.Uniform(0, 1024), rng.Uniform(0, 1024)}, 0.75));
        }
      }
      prev_off = off;
      prev_h = h;
      s = s1;
    }
  }
  // Ground: world-aligned 16 m tiles within 26 m of the path; the texture
  // coordinates are world x, z, so the texture is continuous across tiles.
  internal::AddGroundTiles(line, 4.0, 26.0, 16.0, ground_y, 4, ground_tpm, 0.8, &w);
  // Parked boxes ("cars") 3.2-4.2 m from the path centre.
  for (double s = 10; s < arc_end; s += rng.Uniform(12, 30)) {
    Eigen::Vector2d p, t;
    line.At(s, &p, &t);
    const int side = rng.Uniform() < 0.5 ? -1 : 1;
    const Eigen::Vector2d c = p + side * rng.Uniform(3.2, 4.2) * Lateral(t);
    const double yaw = std::atan2(t.x(), t.y());
    w.AddBox(c.x(), c.y(), ground_y, 1.8, rng.Uniform(1.3, 1.7), 4.2, yaw, 5, box_tpm);
  }
  return w;
}

std::vector<std::string> ScenarioNames() {
  return {"still", "rotate90",   "forward", "sideways", "free",
          "johansson6", "drive", "town",    "highway",  "rover", "rover_slip", "handheld"};
}

StatusOr<Scenario> MakeScenario(const std::string& name, int frames, std::uint64_t seed) {
  Scenario sc;
  sc.name = name;
  sc.frame_interval_s = 0.1;
  VO_ASSIGN_OR_RETURN(sc.T_world_cam, MakeTrajectory(name, frames, seed));
  if (name == "drive") {
    sc.camera = KittiLikeCamera();
    sc.world = std::make_shared<World>(MakeStreetWorld(sc.T_world_cam, seed));
  } else if (name == "town") {
    sc.camera = KittiLikeCamera();
    sc.world = std::make_shared<World>(MakeTownWorld(sc.T_world_cam, seed));
  } else if (name == "highway") {
    // The world follows the road's centre line, not the camera (whose lane
    // changes must show against it).
    Poses centre;
    (void)HighwayTrajectory(static_cast<int>(sc.T_world_cam.size()), seed, &centre);
    sc.camera = KittiLikeCamera();
    sc.world = std::make_shared<World>(MakeHighwayWorld(centre, seed));
  } else if (name == "rover") {
    sc.camera = NavcamLikeCamera();
    sc.world = std::make_shared<World>(MakeRoverWorld(sc.T_world_cam, seed));
    sc.frame_interval_s = 1.0;  // MER-like: 5-10 cm/s, 5-10 deg/s turns
  } else if (name == "rover_slip") {
    RoverSlipDrive d = RoverSlipTrajectory(static_cast<int>(sc.T_world_cam.size()), seed);
    sc.camera = NavcamLikeCamera();
    sc.world = std::make_shared<World>(MakeRoverWorld(sc.T_world_cam, seed));
    sc.frame_interval_s = 1.0;
    sc.platform_prior = std::move(d.T_start_platform);
    sc.T_platform_cam = d.T_platform_cam;
  } else if (name == "handheld") {
    sc.camera = EurocLikeCamera();
    sc.world = std::make_shared<World>(MakeLabWorld(seed));
    sc.frame_interval_s = 0.05;  // 20 Hz, EuRoC
  } else {
    sc.camera = DefaultTestCamera();
    sc.world = std::make_shared<World>(MakeRoomWorld(seed));
  }
  return sc;
}

std::vector<int> KeptFrames(int n, double p, std::uint64_t seed) {
  internal::Rng rng(seed * 7 + 3);
  std::vector<int> kept;
  for (int i = 0; i < n; ++i) {
    if (i == 0 || rng.Uniform() >= p) kept.push_back(i);
  }
  return kept;
}

}  // namespace sim
}  // namespace vo
