// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Building blocks shared by the scene generators of src/sim (private to the
// library): a quad constructor, a horizontal polyline with arc-length
// parametrisation (scenes laid out along a path), and a few solids.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "vo/sim/world.h"

namespace vo {
namespace sim {
namespace internal {

inline Quad MakeQuad(const Eigen::Vector3d& o, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                     double w, double h, int tex, double tpm, const Eigen::Vector2d& off,
                     double albedo = 1.0) {
  Quad q;
  q.origin = o;
  q.axis_u = u;
  q.axis_v = v;
  q.width = w;
  q.height = h;
  q.texture = tex;
  q.texels_per_m = tpm;
  q.texture_offset = off;
  q.albedo = albedo;
  return q;
}

/// Rotations about the camera axes (rad).
inline Eigen::Matrix3d Rx(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
inline Eigen::Matrix3d Ry(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
inline Eigen::Matrix3d Rz(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

/// Points (x, z) of the horizontal plane y = const (camera axes: x right, z
/// forward, y down). Headings are measured from +z towards +x, so the camera
/// +x (right) of a tangent t = (sin h, cos h) is Lateral(t) = (cos h, -sin h).
inline Eigen::Vector2d Lateral(const Eigen::Vector2d& t) { return {t.y(), -t.x()}; }
inline Eigen::Vector3d To3(const Eigen::Vector2d& p, double y) { return {p.x(), y, p.y()}; }
inline Eigen::Vector3d Horizontal3(const Eigen::Vector2d& d) { return {d.x(), 0.0, d.y()}; }

/// Horizontal forward direction (x, z) of a camera pose (its z axis).
inline Eigen::Vector2d Forward2(const Eigen::Isometry3d& T) {
  const Eigen::Vector2d f(T.linear()(0, 2), T.linear()(2, 2));
  return f.norm() > 1e-9 ? Eigen::Vector2d(f.normalized()) : Eigen::Vector2d(0, 1);
}

/// A polyline through the horizontal positions of a path of poses, extended
/// straight by `before_m` before the first and `after_m` after the last pose
/// (along their headings), with vertices at least `min_spacing_m` apart,
/// parametrised by arc length s.
class Polyline {
 public:
  Polyline(const std::vector<Eigen::Isometry3d>& path, double before_m, double after_m,
           double min_spacing_m = 0.5) {
    if (path.empty()) {
      pts_ = {{0, -before_m}, {0, after_m}};
    } else {
      const Eigen::Vector2d p0(path.front().translation().x(), path.front().translation().z());
      const Eigen::Vector2d f0 = Forward2(path.front());
      for (double k = before_m; k > 0; k -= 2.0) pts_.push_back(p0 - k * f0);
      for (const auto& T : path) {
        const Eigen::Vector2d p(T.translation().x(), T.translation().z());
        if (pts_.empty() || (p - pts_.back()).norm() > min_spacing_m) pts_.push_back(p);
      }
      const Eigen::Vector2d pe(path.back().translation().x(), path.back().translation().z());
      const Eigen::Vector2d fe = Forward2(path.back());
      for (double k = 2.0; k <= after_m; k += 2.0) pts_.push_back(pe + k * fe);
      if (pts_.size() < 2) pts_.push_back(pts_.back() + Eigen::Vector2d(0, 1));
    }
    arc_.assign(pts_.size(), 0.0);
    for (std::size_t i = 1; i < pts_.size(); ++i) {
      arc_[i] = arc_[i - 1] + (pts_[i] - pts_[i - 1]).norm();
    }
  }
  double length() const { return arc_.back(); }
  /// Point and unit tangent at arc length s (clamped to [0, length()]).
  void At(double s, Eigen::Vector2d* p, Eigen::Vector2d* tangent) const {
    s = std::clamp(s, 0.0, arc_.back());
    std::size_t i = std::upper_bound(arc_.begin(), arc_.end(), s) - arc_.begin();
    i = std::clamp<std::size_t>(i, 1, pts_.size() - 1);
    const double seg = std::max(1e-9, arc_[i] - arc_[i - 1]);
    const double f = (s - arc_[i - 1]) / seg;
    *p = pts_[i - 1] + f * (pts_[i] - pts_[i - 1]);
    const Eigen::Vector2d d = pts_[i] - pts_[i - 1];
    *tangent = d.norm() > 1e-12 ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d(0, 1);
  }
  Eigen::Vector2d Point(double s) const {
    Eigen::Vector2d p, t;
    At(s, &p, &t);
    return p;
  }
  Eigen::Vector2d Tangent(double s) const {
    Eigen::Vector2d p, t;
    At(s, &p, &t);
    return t;
  }
  /// Signed curvature (1/m, > 0 turning right, i.e. towards camera +x) from
  /// the heading change over [s - h, s + h].
  double Curvature(double s, double h = 1.0) const {
    const Eigen::Vector2d a = Tangent(s - h), b = Tangent(s + h);
    // Heading grows towards +x: h = atan2(t.x, t.z); the change is
    // atan2(a x b) with the 2-D cross product taken as (a.z b.x - a.x b.z).
    const double dh = std::atan2(a.y() * b.x() - a.x() * b.y(), a.dot(b));
    return dh / (2.0 * h);
  }
  const std::vector<Eigen::Vector2d>& points() const { return pts_; }

 private:
  std::vector<Eigen::Vector2d> pts_;
  std::vector<double> arc_;
};

/// A box whose base is at height floor_y (y down: the box occupies
/// [floor_y - h, floor_y]) with a bottom face too (World::AddBox has none),
/// for solids seen from below (tree crowns, bridge decks).
inline void AddClosedBox(World* w, double cx, double cz, double floor_y, double wx, double h,
                         double dz, double yaw, int texture, double tpm) {
  w->AddBox(cx, cz, floor_y, wx, h, dz, yaw, texture, tpm);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d ex = R.col(0), ez = R.col(2);
  const Eigen::Vector3d o = Eigen::Vector3d(cx, floor_y, cz) - 0.5 * wx * ex - 0.5 * dz * ez;
  w->AddQuad(MakeQuad(o, ex, ez, wx, dz, texture, tpm, {37.0 * cx, 53.0 * cz}, 0.7));
}

/// Ground: world-aligned square tiles of `tile` m at y = ground_y covering
/// every point within `reach` m (per axis) of the polyline, sampled every
/// `step` m of arc length; texture coordinates are world x, z, so the texture
/// is continuous across tiles.
inline void AddGroundTiles(const Polyline& line, double step, double reach, double tile,
                           double ground_y, int texture, double tpm, double albedo, World* w) {
  std::set<std::pair<int, int>> tiles;
  for (double s = 0; s <= line.length(); s += step) {
    const Eigen::Vector2d p = line.Point(s);
    for (int ix = static_cast<int>(std::floor((p.x() - reach) / tile));
         ix <= static_cast<int>(std::floor((p.x() + reach) / tile)); ++ix) {
      for (int iz = static_cast<int>(std::floor((p.y() - reach) / tile));
           iz <= static_cast<int>(std::floor((p.y() + reach) / tile)); ++iz) {
        tiles.insert({ix, iz});
      }
    }
  }
  for (const auto& [ix, iz] : tiles) {
    w->AddQuad(MakeQuad({ix * tile, ground_y, iz * tile}, Eigen::Vector3d::UnitX(),
                        Eigen::Vector3d::UnitZ(), tile, tile, texture, tpm,
                        {ix * tile * tpm, iz * tile * tpm}, albedo));
  }
}

}  // namespace internal
}  // namespace sim
}  // namespace vo
