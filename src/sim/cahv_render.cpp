// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/sim/cahv_render.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace vo {
namespace sim {
namespace {

constexpr double kDensity = 2.0;  // pinhole focal length over the model's
constexpr int kMargin = 3;        // pinhole pixels around the model's field of view

// Rays of pixels along the model's four edges, every 4 px.
bool EdgeTangents(const CahvFamilyModel& m, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  const int w = m.cahv().width, h = m.cahv().height;
  *lo = Eigen::Vector2d::Constant(1e30);
  *hi = Eigen::Vector2d::Constant(-1e30);
  auto add = [&](double x, double y) {
    CameraRay ray;
    if (!m.Unproject(Eigen::Vector2d(x, y), &ray)) return false;
    if (!(ray.direction.z() > std::cos(80.0 * M_PI / 180.0))) return false;
    const Eigen::Vector2d t = ray.direction.head<2>() / ray.direction.z();
    *lo = lo->cwiseMin(t);
    *hi = hi->cwiseMax(t);
    return true;
  };
  for (int x = 0; x < w; x += 4) {
    if (!add(x, 0) || !add(x, h - 1)) return false;
  }
  for (int y = 0; y < h; y += 4) {
    if (!add(0, y) || !add(w - 1, y)) return false;
  }
  return add(w - 1, h - 1);
}

}  // namespace

StatusOr<CahvViewRenderer> CahvViewRenderer::Create(const CahvFamilyModel& model) {
  VO_RETURN_IF_ERROR(model.Validate("RenderCahvView model"));
  const CahvModel& c = model.cahv();
  if (c.width <= 0 || c.height <= 0) {
    return InvalidArgumentError("RenderCahvView: the model has no Dimensions");
  }
  Eigen::Vector2d lo, hi;
  if (!EdgeTangents(model, &lo, &hi)) {
    return InvalidArgumentError(
        "RenderCahvView: the model sees beyond 80 deg off the view's z axis (or has no ray "
        "for an edge pixel)");
  }
  CahvViewRenderer r;
  r.center_ = c.C;
  // The intermediate pinhole at C, the view's axes.
  StereoCamera& pin = r.pinhole_;
  pin.fx = pin.fy = kDensity * std::max(c.hs(), c.vs());
  pin.cx = -lo.x() * pin.fx + kMargin;
  pin.cy = -lo.y() * pin.fy + kMargin;
  pin.width = static_cast<int>(std::ceil((hi.x() - lo.x()) * pin.fx)) + 2 * kMargin + 1;
  pin.height = static_cast<int>(std::ceil((hi.y() - lo.y()) * pin.fy)) + 2 * kMargin + 1;
  pin.baseline = 1.0;
  r.map_x_.create(c.height, c.width, CV_32FC1);
  r.map_y_.create(c.height, c.width, CV_32FC1);
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      CameraRay ray;
      float x = -1.0f, y = -1.0f;
      if (model.Unproject(Eigen::Vector2d(u, v), &ray) && ray.direction.z() > 0) {
        x = static_cast<float>(pin.fx * ray.direction.x() / ray.direction.z() + pin.cx);
        y = static_cast<float>(pin.fy * ray.direction.y() / ray.direction.z() + pin.cy);
      }
      r.map_x_.at<float>(v, u) = x;
      r.map_y_.at<float>(v, u) = y;
    }
  }
  return r;
}

Status CahvViewRenderer::Render(const World& world, const Eigen::Isometry3d& T_world_view,
                                const RenderOptions& options, std::uint64_t noise_seed,
                                cv::Mat* image) const {
  Eigen::Isometry3d T_world_pin = T_world_view;
  T_world_pin.translation() += T_world_view.linear() * center_;
  cv::Mat rendered;
  VO_RETURN_IF_ERROR(RenderView(world, pinhole_, T_world_pin, options, noise_seed, &rendered));
  cv::remap(rendered, *image, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return OkStatus();
}

Status RenderCahvView(const World& world, const CahvFamilyModel& model,
                      const Eigen::Isometry3d& T_world_view, const RenderOptions& options,
                      std::uint64_t noise_seed, cv::Mat* image) {
  VO_ASSIGN_OR_RETURN(CahvViewRenderer r, CahvViewRenderer::Create(model));
  return r.Render(world, T_world_view, options, noise_seed, image);
}

Status RenderCahvStereo(const World& world, const CahvViewRenderer& left,
                        const CahvViewRenderer& right, const Eigen::Isometry3d& T_world_rig,
                        const RenderOptions& options, std::uint64_t noise_seed,
                        StereoFrame* frame) {
  VO_RETURN_IF_ERROR(options.Validate().WithContext("RenderOptions"));
  RenderOptions pair = options;  // one gain for the pair, as RenderStereo
  pair.gain = FrameGain(options, noise_seed);
  pair.gain_jitter = 0.0;
  VO_RETURN_IF_ERROR(left.Render(world, T_world_rig, pair, 2 * noise_seed, &frame->left));
  return right.Render(world, T_world_rig, pair, 2 * noise_seed + 1, &frame->right);
}

Status RenderCahvStereo(const World& world, const CahvFamilyModel& left,
                        const CahvFamilyModel& right, const Eigen::Isometry3d& T_world_rig,
                        const RenderOptions& options, std::uint64_t noise_seed,
                        StereoFrame* frame) {
  VO_ASSIGN_OR_RETURN(CahvViewRenderer l, CahvViewRenderer::Create(left));
  VO_ASSIGN_OR_RETURN(CahvViewRenderer r, CahvViewRenderer::Create(right));
  return RenderCahvStereo(world, l, r, T_world_rig, options, noise_seed, frame);
}

}  // namespace sim
}  // namespace vo
