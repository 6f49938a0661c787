// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Issue 12 scenario "highway": 2.5-3 m per frame with lane changes on a
// three-lane road, structure beside the road at 5-60 m all along.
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
constexpr double kLane = 3.5;                    // m, lane width
constexpr double kRollPerLateral = 0.15 * kDeg;  // rad per m/s^2, outwards

// A lane change from lateral offset d0 to d1 during [t0, t0 + T] with the
// raised-cosine profile d0 + (d1 - d0) (1 - cos(pi tau / T)) / 2.
struct LaneChange {
  double t0, T, d0, d1;
};

// Lateral offset (m, camera +x), its rate (m/s) and acceleration (m/s^2) at t.
void LaneOffset(const std::vector<LaneChange>& changes, double t, double* d, double* rate,
                double* acc) {
  *d = 0;
  *rate = 0;
  *acc = 0;
  for (const LaneChange& c : changes) {
    if (t < c.t0) break;
    if (t >= c.t0 + c.T) {
      *d = c.d1;
      continue;
    }
    const double w = M_PI / c.T, a = w * (t - c.t0);
    *d = c.d0 + 0.5 * (c.d1 - c.d0) * (1.0 - std::cos(a));
    *rate = 0.5 * (c.d1 - c.d0) * w * std::sin(a);
    *acc = 0.5 * (c.d1 - c.d0) * w * w * std::cos(a);
    break;
  }
}


using internal::Rx;
using internal::Ry;
using internal::Rz;

}  // namespace

Poses HighwayTrajectory(int frames, std::uint64_t seed, Poses* road_centre) {
  internal::Rng rng(seed * 104729ULL + 7);
  const double v0 = rng.Uniform(26.5, 28.5), v_phase = rng.Uniform(0, 2 * M_PI);
  // Centre-line curvature: two sinusoids in arc length, |kappa| <= 0.0018 1/m.
  const double a1 = rng.Uniform(0.0009, 0.0011), l1 = rng.Uniform(1200, 1800),
               p1 = rng.Uniform(0, 2 * M_PI);
  const double a2 = rng.Uniform(0.0005, 0.0007), l2 = rng.Uniform(500, 800),
               p2 = rng.Uniform(0, 2 * M_PI);
  const double pp1 = rng.Uniform(0, 2 * M_PI), pp2 = rng.Uniform(0, 2 * M_PI),
               pr = rng.Uniform(0, 2 * M_PI), pb = rng.Uniform(0, 2 * M_PI);
  // Lane changes: from the middle lane to either side, from a side lane back
  // to the middle; 3-4 s each, 3-6 s apart.
  std::vector<LaneChange> changes;
  int lane = 0;
  for (double t = rng.Uniform(2.0, 4.0); t < frames * kDt;) {
    const double T = rng.Uniform(3.0, 4.0);
    const int next = lane != 0 ? 0 : (rng.Uniform() < 0.5 ? -1 : 1);
    changes.push_back({t, T, kLane * lane, kLane * next});
    lane = next;
    t += T + rng.Uniform(3.0, 6.0);
  }
  auto pitch_at = [&](double s) {
    return 0.25 * kDeg * std::sin(2 * M_PI * s / 37.0 + pp1) +
           0.15 * kDeg * std::sin(2 * M_PI * s / 11.0 + pp2);
  };
  auto bounce_at = [&](double s) { return 0.015 * std::sin(2 * M_PI * s / 17.0 + pb); };
  auto roll_road_at = [&](double s) { return 0.2 * kDeg * std::sin(2 * M_PI * s / 53.0 + pr); };
  const double pitch0 = pitch_at(0), bounce0 = bounce_at(0);
  double roll0 = 0;

  Poses p;
  if (road_centre) road_centre->clear();
  double s = 0, heading_c = 0;
  Eigen::Vector2d c(0, 0);  // centre line (x, z)
  for (int i = 0; i < frames; ++i) {
    const double t = i * kDt;
    const double v = v0 + 0.8 * std::sin(2 * M_PI * t / 20.0 + v_phase);
    double d, rate, acc;
    LaneOffset(changes, t, &d, &rate, &acc);
    const double kappa =
        a1 * std::sin(2 * M_PI * s / l1 + p1) + a2 * std::sin(2 * M_PI * s / l2 + p2);
    // Roll: outwards with the lateral acceleration of the curve and of the
    // lane change (> 0 towards +x), plus road camber.
    const double roll = -kRollPerLateral * (v * v * kappa + acc) + roll_road_at(s);
    if (i == 0) roll0 = roll;
    const Eigen::Vector2d n(std::cos(heading_c), -std::sin(heading_c));  // camera +x of the road
    const double heading = heading_c + std::atan2(rate, v);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Ry(heading) * Rx(pitch_at(s) - pitch0) * Rz(roll - roll0);
    const Eigen::Vector2d pos = c + d * n;
    T.translation() = Eigen::Vector3d(pos.x(), bounce_at(s) - bounce0, pos.y());
    p.push_back(T);
    if (road_centre) {
      Eigen::Isometry3d C = Eigen::Isometry3d::Identity();
      C.linear() = Ry(heading_c);
      C.translation() = Eigen::Vector3d(c.x(), 0, c.y());
      road_centre->push_back(C);
    }
    // Advance the centre line in sub-steps (smooth curve).
    const int sub = 10;
    const double ds = v * kDt / sub;
    for (int k = 0; k < sub; ++k) {
      const double kk =
          a1 * std::sin(2 * M_PI * s / l1 + p1) + a2 * std::sin(2 * M_PI * s / l2 + p2);
      heading_c += kk * ds;
      c += ds * Eigen::Vector2d(std::sin(heading_c), std::cos(heading_c));
      s += ds;
    }
  }
  return p;
}

World MakeHighwayWorld(const std::vector<Eigen::Isometry3d>& road_centre, std::uint64_t seed) {
  using internal::AddClosedBox;
  using internal::Horizontal3;
  using internal::Lateral;
  using internal::MakeQuad;
  using internal::To3;
  // Textures 0-3: walls, trees, buildings; 4: ground; 5: asphalt.
  World w(seed, 6, 1024);
  internal::Rng rng(seed + 59);
  const double ground_y = 1.65;
  const Eigen::Vector3d UP(0, -1, 0);
  const internal::Polyline line(road_centre, 30.0, 250.0);
  const double L = line.length();
  auto rnd_off = [&] { return Eigen::Vector2d(rng.Uniform(0, 1024), rng.Uniform(0, 1024)); };
  auto yaw_at = [&](double s) {
    const Eigen::Vector2d t = line.Tangent(s);
    return std::atan2(t.x(), t.y());
  };
  // A vertical wall along the road at lateral offset `lat` (signed, + right)
  // from s0 to s1 in chords of <= 10 m (consecutive chords share end points).
  auto wall = [&](double s0, double s1, double lat, double height, int tex, double tpm,
                  double albedo) {
    for (double s = s0; s < s1 - 0.1; s += 10.0) {
      const double e = std::min(s1, s + 10.0);
      const Eigen::Vector2d a = line.Point(s) + lat * Lateral(line.Tangent(s));
      const Eigen::Vector2d b = line.Point(e) + lat * Lateral(line.Tangent(e));
      const double len = (b - a).norm();
      if (len < 0.1) continue;
      w.AddQuad(MakeQuad(To3(a, ground_y), Horizontal3((b - a) / len), UP, len, height, tex, tpm,
                         {s * tpm, 37.0 * lat}, albedo));
    }
  };

  // Ground: world-aligned 20 m tiles within 120 m of the centre line (the
  // horizon of a 200 m view).
  const double ground_tpm = 60;
  internal::AddGroundTiles(line, 5.0, 120.0, 20.0, ground_y, 4, ground_tpm, 0.85, &w);
  // Asphalt: 14 m wide strips of 10 m (+0.6 m overlap, which covers the wedge
  // gaps on the outside of the curve) just above the ground; consecutive
  // strips alternate 2 mm in height so that the overlap has a definite winner.
  const double asphalt_tpm = 50;
  int k = 0;
  for (double s = 0; s < L; s += 10.0, ++k) {
    const Eigen::Vector2d p = line.Point(s), t = line.Tangent(s);
    w.AddQuad(MakeQuad(To3(p - 7.0 * Lateral(t), ground_y - 0.004 - 0.002 * (k % 2)),
                       Horizontal3(t), Horizontal3(Lateral(t)), 10.6, 14.0, 5, asphalt_tpm,
                       {s * asphalt_tpm, 0.0}, 0.55));
  }
  // Lane markings, 1.2 cm above the ground: dashed (6 m line, 12 m gap) between
  // the lanes at +-1.75 m, solid edge lines at +-5.25 m.
  const double mark_y = ground_y - 0.012, mark_tpm = 150;
  for (double lat : {-1.75, 1.75}) {
    for (double s = rng.Uniform(0, 18); s < L; s += 18.0) {
      const Eigen::Vector2d p = line.Point(s), t = line.Tangent(s);
      w.AddQuad(MakeQuad(To3(p + (lat - 0.075) * Lateral(t), mark_y), Horizontal3(t),
                         Horizontal3(Lateral(t)), 6.0, 0.15, 5, mark_tpm, rnd_off(), 1.3));
    }
  }
  for (double lat : {-5.25, 5.25}) {
    for (double s = 0; s < L; s += 10.0) {
      const Eigen::Vector2d a = line.Point(s) + (lat - 0.1) * Lateral(line.Tangent(s));
      const Eigen::Vector2d b = line.Point(std::min(L, s + 10.0)) +
                                (lat - 0.1) * Lateral(line.Tangent(std::min(L, s + 10.0)));
      const double len = (b - a).norm();
      if (len < 0.1) continue;
      const Eigen::Vector2d u = (b - a) / len;
      w.AddQuad(MakeQuad(To3(a, mark_y), Horizontal3(u), Horizontal3(Lateral(u)), len, 0.2, 5,
                         mark_tpm, {s * mark_tpm, 0.0}, 1.3));
    }
  }
  // Concrete barriers (0.9 m) on both sides at 8 m from the centre line.
  wall(0, L, -8.0, 0.9, 2, 100, 0.9);
  wall(0, L, 8.0, 0.9, 2, 100, 0.9);

  // Beyond the barriers, per side, stretches of 60-200 m of one kind each.
  for (int side = -1; side <= 1; side += 2) {
    for (double s0 = 0; s0 < L;) {
      const double s1 = std::min(L, s0 + rng.Uniform(60, 200));
      const int kind = rng.UniformInt(4);
      if (kind == 0) {  // a row of trees: trunk and a crown (closed box)
        for (double s = s0 + rng.Uniform(0, 5); s < s1; s += rng.Uniform(5, 10)) {
          const Eigen::Vector2d c =
              line.Point(s) + side * rng.Uniform(11, 18) * Lateral(line.Tangent(s));
          const double trunk = rng.Uniform(1.5, 2.5), crown = rng.Uniform(2.5, 4.0);
          const double yaw = rng.Uniform(0, M_PI);
          w.AddBox(c.x(), c.y(), ground_y, 0.4, trunk + 0.2, 0.4, yaw, 3, 120);
          AddClosedBox(&w, c.x(), c.y(), ground_y - trunk, crown, rng.Uniform(2.5, 5.0),
                       crown * rng.Uniform(0.8, 1.2), yaw, rng.UniformInt(4), 80);
        }
      } else if (kind == 1) {  // noise wall
        wall(s0, s1, side * rng.Uniform(10, 12), rng.Uniform(3, 5), 1, 70, rng.Uniform(0.8, 1.1));
      } else if (kind == 2) {  // buildings set back, bushes in front
        for (double s = s0; s < s1;) {
          const double e = std::min(s1, s + rng.Uniform(15, 40));
          wall(s, e, side * rng.Uniform(16, 25), rng.Uniform(6, 15), rng.UniformInt(4), 50,
               rng.Uniform(0.8, 1.2));
          s = e + rng.Uniform(0, 8);
        }
        for (double s = s0 + rng.Uniform(0, 8); s < s1; s += rng.Uniform(8, 15)) {
          const Eigen::Vector2d c =
              line.Point(s) + side * rng.Uniform(10, 14) * Lateral(line.Tangent(s));
          const double b = rng.Uniform(1.0, 2.5);
          w.AddBox(c.x(), c.y(), ground_y, b, rng.Uniform(1.0, 2.2), b, rng.Uniform(0, M_PI),
                   rng.UniformInt(4), 100);
        }
      } else {  // scattered bushes and sheds
        for (double s = s0 + rng.Uniform(0, 6); s < s1; s += rng.Uniform(4, 8)) {
          const Eigen::Vector2d c =
              line.Point(s) + side * rng.Uniform(10, 25) * Lateral(line.Tangent(s));
          const double b = rng.Uniform(1.0, 3.0);
          w.AddBox(c.x(), c.y(), ground_y, b, rng.Uniform(1.0, 3.0), b * rng.Uniform(0.7, 1.5),
                   rng.Uniform(0, M_PI), rng.UniformInt(4), 100);
        }
      }
      s0 = s1;
    }
  }
  // Overpasses every 250-400 m: a 12 m deck 5.5 m above the road on pillars
  // outside the barriers.
  for (double s = rng.Uniform(150, 250); s < L; s += rng.Uniform(250, 400)) {
    const Eigen::Vector2d p = line.Point(s), t = line.Tangent(s);
    const double yaw = yaw_at(s);
    AddClosedBox(&w, p.x(), p.y(), ground_y - 5.5, 60.0, 1.2, 12.0, yaw, rng.UniformInt(4), 60);
    for (double lat : {-22.0, -10.5, 10.5, 22.0}) {
      const Eigen::Vector2d q = p + lat * Lateral(t);
      w.AddBox(q.x(), q.y(), ground_y, 1.2, 5.5, 1.2, yaw, 2, 100);
    }
  }
  return w;
}

}  // namespace sim
}  // namespace vo
