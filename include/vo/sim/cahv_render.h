// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Raw images through CAHV-family cameras (issue 15): the renderer's camera
// option for JPL models. A view is rendered as a pinhole image (RenderView)
// that covers the model's field of view at 2x the model's focal length,
// then resampled through the model: each model pixel's ray is projected into
// the pinhole image (bilinear). Noise and blur are those of the pinhole image
// (so they are resampled too); CAHVORE's pupil offset is ignored (the rays
// are taken from C; it is millimetres). Same inputs -> identical bytes.
#pragma once

#include <cstdint>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "vo/camera/cahv.h"
#include "vo/sim/world.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {
namespace sim {

/// One CAHV-family view prepared once: its intermediate pinhole camera and
/// each model pixel's position in the pinhole image (the model's rays, which
/// depend on the model alone). Rendering many frames through one renderer
/// gives the bytes of RenderCahvView without solving every pixel's ray again
/// (about a fifth of a frame's time for a CAHVOR model, measured session 16).
class CahvViewRenderer {
 public:
  /// Errors: an invalid model, no Dimensions, a field of view beyond 80 deg
  /// off the view's z axis.
  static StatusOr<CahvViewRenderer> Create(const CahvFamilyModel& model);

  /// The raw view at T_world_view (CV_8UC1, the model's Dimensions).
  Status Render(const World& world, const Eigen::Isometry3d& T_world_view,
                const RenderOptions& options, std::uint64_t noise_seed, cv::Mat* image) const;

 private:
  CahvViewRenderer() = default;
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();  // the model's C, view frame
  StereoCamera pinhole_;
  cv::Mat map_x_, map_y_;  // CV_32FC1, -1 where a pixel has no forward ray
};

/// The raw view of `model` (expressed in the view frame, T_world_view; its
/// Dimensions give the image size, CV_8UC1): CahvViewRenderer::Create(model)
/// then Render. Errors: those of Create.
Status RenderCahvView(const World& world, const CahvFamilyModel& model,
                      const Eigen::Isometry3d& T_world_view, const RenderOptions& options,
                      std::uint64_t noise_seed, cv::Mat* image);

/// The raw stereo pair of two models expressed in the rig frame at
/// T_world_rig (e.g. left C = 0, right C = (b, 0, 0)); left noise seed
/// 2*noise_seed, right 2*noise_seed+1, one gain for both (as RenderStereo).
Status RenderCahvStereo(const World& world, const CahvFamilyModel& left,
                        const CahvFamilyModel& right, const Eigen::Isometry3d& T_world_rig,
                        const RenderOptions& options, std::uint64_t noise_seed,
                        StereoFrame* frame);

/// RenderCahvStereo through two prepared views (the same bytes).
Status RenderCahvStereo(const World& world, const CahvViewRenderer& left,
                        const CahvViewRenderer& right, const Eigen::Isometry3d& T_world_rig,
                        const RenderOptions& options, std::uint64_t noise_seed,
                        StereoFrame* frame);

}  // namespace sim
}  // namespace vo
