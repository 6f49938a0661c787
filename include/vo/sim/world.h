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
/// EuRoC-like rectified camera (MAV stereo head, cam0 intrinsics): 752x480,
/// fx = fy = 458.654, cx = 367.215, cy = 248.375, baseline 0.110 m.
StereoCamera EurocLikeCamera();
/// Mars-rover navcam-like rectified camera (MER: 45 deg field of view, 20 cm
/// baseline), at a reduced 640x480 for rendering speed: fx = fy = 772.55
/// (45 deg horizontal), cx = 319.5, cy = 239.5, baseline 0.20 m.
StereoCamera NavcamLikeCamera();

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
  /// Per-frame gain change (auto-exposure flicker, issue 12): each frame's gain
  /// is gain * g with g uniform in [1 - gain_jitter, 1 + gain_jitter], drawn
  /// from the frame's noise seed (FrameGain), identical for both cameras of a
  /// stereo pair. [0, 1); 0 = off (and no random draw).
  double gain_jitter = 0.0;
  double exposure = 0.0;     ///< added after gain, grey levels
  int supersample = 1;       ///< 1 or 2 (render at 2x and area-average)
  double max_distance_m = 200.0;  ///< rectangles entirely farther are skipped, > 0
  template <class V>
  void ForEachField(V& v) {
    v("noise_sigma", noise_sigma);
    v("blur_sigma", blur_sigma);
    v("gain", gain);
    v("gain_jitter", gain_jitter);
    v("exposure", exposure);
    v("supersample", supersample);
    v("max_distance_m", max_distance_m);
  }
  Status Validate() const {
    VO_VALIDATE(noise_sigma >= 0, "noise_sigma", noise_sigma);
    VO_VALIDATE(blur_sigma >= 0, "blur_sigma", blur_sigma);
    VO_VALIDATE(gain > 0, "gain", gain);
    VO_VALIDATE(gain_jitter >= 0 && gain_jitter < 1, "gain_jitter", gain_jitter);
    VO_VALIDATE(supersample == 1 || supersample == 2, "supersample", supersample);
    VO_VALIDATE(max_distance_m > 0, "max_distance_m", max_distance_m);
    return OkStatus();
  }
};

/// The gain a frame is rendered with: options.gain, times the draw of
/// options.gain_jitter from `frame_seed` (the noise_seed given to RenderStereo).
double FrameGain(const RenderOptions& options, std::uint64_t frame_seed);

/// Renders the view of a pinhole camera at T_world_view (fx, fy, cx, cy,
/// width, height of `camera`; baseline unused) into CV_8UC1. `depth` (may be
/// null) receives CV_32F Z in metres (0 where the sky is seen) at the output
/// size (with supersample = 2: nearest of the 2x2 sub-pixels, i.e. offset by
/// a quarter pixel); noise uses `noise_seed`, the gain is
/// FrameGain(options, noise_seed).
Status RenderView(const World& world, const StereoCamera& camera,
                  const Eigen::Isometry3d& T_world_view, const RenderOptions& options,
                  std::uint64_t noise_seed, cv::Mat* image, cv::Mat* depth = nullptr);

/// Renders the rectified stereo pair of `camera` with the left camera at
/// T_world_cam (right camera at T_world_cam * translation(baseline, 0, 0)).
/// frame->index/timestamp are left to the caller; left noise uses
/// 2*noise_seed, right 2*noise_seed+1; both views use the one gain
/// FrameGain(options, noise_seed).
Status RenderStereo(const World& world, const StereoCamera& camera,
                    const Eigen::Isometry3d& T_world_cam, const RenderOptions& options,
                    std::uint64_t noise_seed, StereoFrame* frame, cv::Mat* left_depth = nullptr);

/// The renderer's nuisances applied to a real (or any 8-bit) stereo pair, in
/// place, as RenderStereo applies them to a rendered one: brightness times
/// FrameGain(options, noise_seed) (one gain for the pair) plus exposure, then
/// Gaussian blur, then pixel noise (left from 2*noise_seed, right from
/// 2*noise_seed+1), rounded to 8 bits. supersample and max_distance_m do not
/// apply. Errors: invalid options, an empty or non-CV_8UC1 image.
Status DegradeStereo(const RenderOptions& options, std::uint64_t noise_seed, StereoFrame* frame);

/// Indoor room, 8 m wide (x in [-4, 4]), floor at y = +1.2, ceiling at
/// y = -1.8, z in [-5, 6], with boxes at 2.5-5 m, for the Johansson scenarios
/// (camera near the origin).
World MakeRoomWorld(std::uint64_t seed = 1);
/// Street canyon along a path of camera poses (T_world_cam, camera y down):
/// ground at 1.65 m below the path, building facades 6-10 m either side with
/// side walls between buildings, parked boxes at ~3.5 m, extending 80 m past
/// the path's end.
World MakeStreetWorld(const std::vector<Eigen::Isometry3d>& path, std::uint64_t seed = 1);

// Worlds of the issue-12 scenarios ("test worlds as hard as users' data"),
// each built around its trajectory (trajectories.h); src/sim/<name>.cpp.
/// Town blocks along a path with 90 deg corners: facades on both sides that
/// follow the corners (split where the street has turned 15 deg, kept >= 3 m
/// from the inside corner's centre), ground 1.65 m below the path, parked
/// boxes and posts along the kerbs (none in the corners), 80 m past the end.
World MakeTownWorld(const std::vector<Eigen::Isometry3d>& path, std::uint64_t seed = 1);
/// A three-lane highway around its centre line (`road_centre`, as returned by
/// HighwayTrajectory): textured ground, asphalt with lane markings, 0.9 m
/// concrete barriers at +-8 m, and beyond them, in stretches, tree rows, noise
/// walls and buildings at 10-25 m plus an overpass every 250-400 m, so that
/// every view has structure at 5-60 m; 250 m past the end.
World MakeHighwayWorld(const std::vector<Eigen::Isometry3d>& road_centre,
                       std::uint64_t seed = 1);
/// Mars-like terrain around a rover path (camera 1.4 m above the ground at
/// y = +1.4): 2.5 m ground tiles tilted by up to 2 deg within 30 m of the path
/// over a flat base, scattered rocks (boxes of 0.1-1 m, none under the camera
/// path), outcrops of 2-6 m at 8-40 m and a ring of ridges at 70-90 m.
World MakeRoverWorld(const std::vector<Eigen::Isometry3d>& path, std::uint64_t seed = 1);
/// A 9 x 10 x 3.5 m lab for HandheldTrajectory (EuRoC Vicon-room-like):
/// x in [-4.5, 4.5], z in [-2.6, 7.4], floor y = +1.45, ceiling y = -2.05,
/// posters on the walls, furniture along the walls and a column at (0, 2.4).
World MakeLabWorld(std::uint64_t seed = 1);

/// A simulated sequence: scene, camera, poses.
struct Scenario {
  std::string name;
  StereoCamera camera;
  std::shared_ptr<const World> world;
  std::vector<Eigen::Isometry3d> T_world_cam;  ///< ground truth per frame
  double frame_interval_s = 0.1;
  /// Issue 15: the platform's dead-reckoned pose per frame in its own start
  /// frame (KITTI pose format on disk), empty when the scenario has none
  /// (only rover_slip has one), and the camera in the platform frame.
  std::vector<Eigen::Isometry3d> platform_prior;
  Eigen::Isometry3d T_platform_cam = Eigen::Isometry3d::Identity();
};
/// Names accepted by MakeScenario: still rotate90 forward sideways free
/// johansson6 drive town highway rover rover_slip handheld.
std::vector<std::string> ScenarioNames();
/// frames < 0: the scenario's default length; `seed` changes the trajectory
/// details and the scene. drive: KittiLikeCamera, the street, 10 Hz; the
/// Johansson scenarios: DefaultTestCamera, the room, 10 Hz. Issue 12:
/// town: KittiLikeCamera, MakeTownWorld, 10 Hz; highway: KittiLikeCamera,
/// MakeHighwayWorld, 10 Hz; rover: NavcamLikeCamera, MakeRoverWorld, 1 Hz
/// (frame_interval_s = 1); rover_slip: the rover with a stuck stretch and a
/// wheel-odometry prior (RoverSlipTrajectory); handheld: EurocLikeCamera, MakeLabWorld, 20 Hz.
StatusOr<Scenario> MakeScenario(const std::string& name, int frames = -1,
                                std::uint64_t seed = 1);

/// Frame drops: the indices (0..n-1) kept when each frame but the first is
/// dropped with probability p (seeded).
std::vector<int> KeptFrames(int n, double drop_probability, std::uint64_t seed);

}  // namespace sim
}  // namespace vo
