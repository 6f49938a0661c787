// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// A deterministic synthetic stereo world: textured rectangles (ground, walls,
// facades, boxes) rendered by per-pixel ray casting into rectified stereo
// pairs with exact ground truth.
//
// * Textures: seeded procedural value noise summed over octaves with
//   amplitude ~ 1/f (the 1/f^2 power spectrum of natural images), plus sharp
//   rectangles, discs and bars so that corners and edges exist. Periodic
//   (wrap-around) and mip-mapped; sampled trilinearly with the level chosen
//   from the pixel footprint, so distant surfaces do not alias.
// * Rendering: for every pixel centre (u, v) the ray K^-1 (u, v, 1) of the
//   left (or right, at +baseline along x) camera is intersected with every
//   rectangle whose clipped screen bounding box contains the pixel; the
//   nearest hit is shaded. Rays that hit nothing see a uniform sky.
// Same world + camera + pose + options + seed → identical bytes.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "vo/camera.h"
#include "vo/config.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {
namespace sim {

/// KITTI-like rectified camera: fx = fy = 718.856, cx = 607.19, cy = 185.22,
/// baseline 0.5372 m, 1241x376.
StereoCamera KittiLikeCamera();
/// Small indoor camera for tests: 640x480, fx = fy = 500, cx = 319.5,
/// cy = 239.5, baseline 0.12 m.
StereoCamera DefaultTestCamera();

/// A textured rectangle: points origin + s * axis_u + t * axis_v with
/// s in [0, width], t in [0, height] (metres). axis_u, axis_v: orthonormal.
struct Quad {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY();
  double width = 1.0;   ///< metres along axis_u, > 0
  double height = 1.0;  ///< metres along axis_v, > 0
  int texture = 0;      ///< index into the world's textures
  double texels_per_m = 100.0;  ///< texture scale, > 0
  Eigen::Vector2d texture_offset = Eigen::Vector2d::Zero();  ///< texels
  double albedo = 1.0;  ///< brightness factor, > 0
};

/// One periodic, mip-mapped grey texture (values ~[0, 1]).
class Texture {
 public:
  /// size: power of two >= 16.
  static Texture Generate(int size, std::uint64_t seed);
  int size() const { return size_; }
  int levels() const { return static_cast<int>(mips_.size()); }
  /// Trilinear sample at texel coordinates (x, y) of level 0 (texel centres
  /// at integers) with a footprint of `footprint` level-0 texels per pixel.
  float Sample(double x, double y, double footprint) const;
  const cv::Mat& level(int l) const { return mips_.at(l); }  ///< CV_32F

 private:
  float SampleLevel(int l, double x, double y) const;
  int size_ = 0;
  std::vector<cv::Mat> mips_;
};

class World {
 public:
  /// Generates `num_textures` textures of `texture_size` texels from `seed`.
  explicit World(std::uint64_t seed = 1, int num_textures = 6, int texture_size = 1024);

  /// Adds a rectangle (axes re-orthonormalised); returns its index.
  int AddQuad(const Quad& quad);
  /// Adds the 4 sides and the top of a box standing on the plane y = floor_y
  /// (y down), centred at (cx, cz), size w (x) x h (height) x d (z) before a
  /// rotation by `yaw_rad` about the vertical (y) axis.
  void AddBox(double cx, double cz, double floor_y, double w, double h, double d,
              double yaw_rad, int texture, double texels_per_m);

  const std::vector<Quad>& quads() const { return quads_; }
  int num_textures() const { return static_cast<int>(textures_->size()); }
  const Texture& texture(int i) const { return textures_->at(i); }
  float sky() const { return sky_; }
  void set_sky(float v) { sky_ = v; }
  std::uint64_t seed() const { return seed_; }

  /// Nearest intersection of the ray origin + t * dir (t > 1e-9) in world
  /// coordinates: hit distance parameter t, quad index, (s, t) on the quad.
  bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double* t,
                 int* quad, Eigen::Vector2d* st) const;
  /// Brightness (~[0, 1]) of quad q at (s, t) metres with a footprint of
  /// `metres_per_pixel` (for the mip level).
  float Shade(int q, double s, double t, double metres_per_pixel) const;

 private:
  std::uint64_t seed_;
  std::shared_ptr<const std::vector<Texture>> textures_;
  std::vector<Quad> quads_;
  float sky_ = 0.7f;
};

struct RenderOptions {
  double noise_sigma = 0.0;  ///< Gaussian pixel noise, grey levels (0..255), >= 0
  double blur_sigma = 0.0;   ///< Gaussian blur before noise, px, >= 0 (0 = none)
  double gain = 1.0;         ///< multiplies the brightness, > 0
  double exposure = 0.0;     ///< added after gain, grey levels
  int supersample = 1;       ///< 1 or 2 (render at 2x and area-average)
  double max_distance_m = 200.0;  ///< rectangles entirely farther are skipped, > 0
  template <class V>
  void ForEachField(V& v) {
    v("noise_sigma", noise_sigma);
    v("blur_sigma", blur_sigma);
    v("gain", gain);
    v("exposure", exposure);
    v("supersample", supersample);
    v("max_distance_m", max_distance_m);
  }
  Status Validate() const {
    VO_VALIDATE(noise_sigma >= 0, "noise_sigma", noise_sigma);
    VO_VALIDATE(blur_sigma >= 0, "blur_sigma", blur_sigma);
    VO_VALIDATE(gain > 0, "gain", gain);
    VO_VALIDATE(supersample == 1 || supersample == 2, "supersample", supersample);
    VO_VALIDATE(max_distance_m > 0, "max_distance_m", max_distance_m);
    return OkStatus();
  }
};

/// Renders the view of a pinhole camera at T_world_view (fx, fy, cx, cy,
/// width, height of `camera`; baseline unused) into CV_8UC1. `depth` (may be
/// null) receives CV_32F Z in metres (0 where the sky is seen) at the output
/// size (with supersample = 2: nearest of the 2x2 sub-pixels, i.e. offset by
/// a quarter pixel); noise uses `noise_seed`.
Status RenderView(const World& world, const StereoCamera& camera,
                  const Eigen::Isometry3d& T_world_view, const RenderOptions& options,
                  std::uint64_t noise_seed, cv::Mat* image, cv::Mat* depth = nullptr);

/// Renders the rectified stereo pair of `camera` with the left camera at
/// T_world_cam (right camera at T_world_cam * translation(baseline, 0, 0)).
/// frame->index/timestamp are left to the caller; left noise uses
/// 2*noise_seed, right 2*noise_seed+1.
Status RenderStereo(const World& world, const StereoCamera& camera,
                    const Eigen::Isometry3d& T_world_cam, const RenderOptions& options,
                    std::uint64_t noise_seed, StereoFrame* frame, cv::Mat* left_depth = nullptr);

/// Indoor room, 8 m wide (x in [-4, 4]), floor at y = +1.2, ceiling at
/// y = -1.8, z in [-5, 6], with boxes at 2.5-5 m, for the Johansson scenarios
/// (camera near the origin).
World MakeRoomWorld(std::uint64_t seed = 1);
/// Street canyon along a path of camera poses (T_world_cam, camera y down):
/// ground at 1.65 m below the path, building facades 6-10 m either side with
/// side walls between buildings, parked boxes at ~3.5 m, extending 80 m past
/// the path's end.
World MakeStreetWorld(const std::vector<Eigen::Isometry3d>& path, std::uint64_t seed = 1);

/// A simulated sequence: scene, camera, poses.
struct Scenario {
  std::string name;
  StereoCamera camera;
  std::shared_ptr<const World> world;
  std::vector<Eigen::Isometry3d> T_world_cam;  ///< ground truth per frame
  double frame_interval_s = 0.1;
};
/// Names accepted by MakeScenario: still rotate90 forward sideways free
/// johansson6 drive.
std::vector<std::string> ScenarioNames();
/// frames < 0: the scenario's default length; drive uses KittiLikeCamera and
/// the street, the others DefaultTestCamera and the room.
StatusOr<Scenario> MakeScenario(const std::string& name, int frames = -1,
                                std::uint64_t seed = 1);

/// Frame drops: the indices (0..n-1) kept when each frame but the first is
/// dropped with probability p (seeded).
std::vector<int> KeptFrames(int n, double drop_probability, std::uint64_t seed);

}  // namespace sim
}  // namespace vo
