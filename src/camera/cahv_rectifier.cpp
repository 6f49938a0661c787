// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Epipolar linearisation of a CAHV-family stereo pair (docs/cahv.md, "The
// linearisation"): the common rotation from the baseline (H') and the mean
// axis (A'), the field of view from rays along the raw image edges, and one
// remap table per camera from projecting each output pixel's ray through the
// raw model.
#include "vo/camera/cahv_rectifier.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "vo/config.h"

namespace vo {
namespace {

// Tangent bounds of the rectified field of view: x = H'.d / A'.d, y = V'.d / A'.d.
struct Bounds {
  double left = -std::numeric_limits<double>::infinity();
  double right = std::numeric_limits<double>::infinity();
  double top = -std::numeric_limits<double>::infinity();
  double bottom = std::numeric_limits<double>::infinity();
};

enum class Edge { kLeft, kRight, kTop, kBottom };

// Pixels along one edge of a w x h image, corners included.
std::vector<Eigen::Vector2d> EdgePixels(Edge edge, int w, int h, int n) {
  std::vector<Eigen::Vector2d> px;
  for (int i = 0; i < n; ++i) {
    const double f = static_cast<double>(i) / (n - 1);
    switch (edge) {
      case Edge::kLeft: px.emplace_back(0.0, f * (h - 1)); break;
      case Edge::kRight: px.emplace_back(w - 1.0, f * (h - 1)); break;
      case Edge::kTop: px.emplace_back(f * (w - 1), 0.0); break;
      case Edge::kBottom: px.emplace_back(f * (w - 1), h - 1.0); break;
    }
  }
  return px;
}

// The rectified tangents of a raw pixel's ray, clamped to the largest angle.
bool RectifiedTangents(const CahvFamilyModel& m, const Eigen::Matrix3d& R, double max_tan,
                       const Eigen::Vector2d& px, Eigen::Vector2d* t) {
  CameraRay ray;
  if (!m.Unproject(px, &ray)) return false;
  const Eigen::Vector3d d = R * ray.direction;
  for (int k = 0; k < 2; ++k) {
    // Beyond 90 deg (d.z <= 0) the tangent's sign is the side the ray is on.
    const double v = d.z() > 0 ? d[k] / d.z() : (d[k] >= 0 ? max_tan : -max_tan);
    (*t)[k] = std::clamp(v, -max_tan, max_tan);
  }
  return true;
}

// Narrows (kValid) or widens (kAll) `b` by the edges of one raw image.
Status AddCameraBounds(const CahvFamilyModel& m, const Eigen::Matrix3d& R,
                       const CahvRectifyOptions& o, const char* which, Bounds* b, bool first) {
  const double max_tan = std::tan(o.max_half_angle_deg * M_PI / 180.0);
  const int w = m.cahv().width, h = m.cahv().height;
  const bool all = o.coverage == CahvCoverage::kAll;
  if (all && first) {
    *b = Bounds{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  }
  for (Edge edge : {Edge::kLeft, Edge::kRight, Edge::kTop, Edge::kBottom}) {
    for (const Eigen::Vector2d& px : EdgePixels(edge, w, h, o.edge_samples)) {
      Eigen::Vector2d t;
      if (!RectifiedTangents(m, R, max_tan, px, &t)) {
        return InvalidArgumentError(std::string(which) + " model has no ray for its edge pixel (" +
                                    std::to_string(px.x()) + ", " + std::to_string(px.y()) +
                                    "): outside the lens's range");
      }
      if (all) {
        b->left = std::min(b->left, t.x());
        b->right = std::max(b->right, t.x());
        b->top = std::min(b->top, t.y());
        b->bottom = std::max(b->bottom, t.y());
        continue;
      }
      if (edge == Edge::kLeft) b->left = std::max(b->left, t.x());
      if (edge == Edge::kRight) b->right = std::min(b->right, t.x());
      if (edge == Edge::kTop) b->top = std::max(b->top, t.y());
      if (edge == Edge::kBottom) b->bottom = std::min(b->bottom, t.y());
    }
  }
  return OkStatus();
}

// Raw pixel of every output pixel of `rect`, through `raw` (-1: none).
void BuildMaps(const CahvModel& rect, const Eigen::Matrix3d& R_rect_world,
               const StereoCamera& cam, const CahvFamilyModel& raw, double range_m,
               cv::Mat* mx, cv::Mat* my) {
  mx->create(cam.height, cam.width, CV_32FC1);
  my->create(cam.height, cam.width, CV_32FC1);
  const Eigen::Matrix3d R_world_rect = R_rect_world.transpose();
  for (int v = 0; v < cam.height; ++v) {
    float* px = mx->ptr<float>(v);
    float* py = my->ptr<float>(v);
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d d_rect((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const Eigen::Vector3d P = rect.C + range_m * (R_world_rect * d_rect.normalized());
      Eigen::Vector2d x;
      if (raw.Project(P, &x)) {
        px[u] = static_cast<float>(x.x());
        py[u] = static_cast<float>(x.y());
      } else {
        px[u] = -1.0f;
        py[u] = -1.0f;
      }
    }
  }
}

// The raw left camera frame of a model, as columns (x = H', y = A x H', z = A).
Eigen::Matrix3d RawCameraAxes(const CahvModel& m) {
  const Eigen::Vector3d z = m.A.normalized();
  const Eigen::Vector3d x = (m.H - m.A.dot(m.H) * m.A).normalized();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

// Both models linear, with the rectified axes and the same hs, hc, vs, vc,
// and the output the input's size: already an epipolar-aligned pinhole pair.
bool IsAlreadyRectified(const CahvFamilyModel& left, const CahvFamilyModel& right,
                        const Eigen::Matrix3d& R_rect_world, int width, int height) {
  if (left.kind() != CahvKind::kCahv || right.kind() != CahvKind::kCahv) return false;
  const CahvModel& l = left.cahv();
  const CahvModel& r = right.cahv();
  if (l.width != width || l.height != height) return false;
  const double tol = 1e-12;
  for (const CahvModel* m : {&l, &r}) {
    const Eigen::Vector3d hp = (m->H - m->hc() * m->A) / m->hs();
    const Eigen::Vector3d vp = (m->V - m->vc() * m->A) / m->vs();
    if ((hp - R_rect_world.row(0).transpose()).norm() > tol ||
        (vp - R_rect_world.row(1).transpose()).norm() > tol ||
        (m->A - R_rect_world.row(2).transpose()).norm() > tol) {
      return false;
    }
  }
  auto same = [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(a)); };
  return same(l.hs(), r.hs()) && same(l.hc(), r.hc()) && same(l.vs(), r.vs()) &&
         same(l.vc(), r.vc());
}

}  // namespace

Status CahvRectifyOptions::Validate() const {
  VO_VALIDATE(width >= 0 && width <= 100000, "width", width);
  VO_VALIDATE(height >= 0 && height <= 100000, "height", height);
  VO_VALIDATE(max_half_angle_deg > 0 && max_half_angle_deg <= 89, "max_half_angle_deg",
              max_half_angle_deg);
  VO_VALIDATE(range_m > 0 && std::isfinite(range_m), "range_m", range_m);
  VO_VALIDATE(edge_samples >= 2 && edge_samples <= 100000, "edge_samples", edge_samples);
  return OkStatus();
}

StatusOr<CahvStereoRectifier> CahvStereoRectifier::Create(const CahvFamilyModel& left,
                                                          const CahvFamilyModel& right,
                                                          const CahvRectifyOptions& o) {
  VO_RETURN_IF_ERROR(o.Validate().WithContext("CahvRectifyOptions"));
  VO_RETURN_IF_ERROR(left.Validate("left"));
  VO_RETURN_IF_ERROR(right.Validate("right"));
  const CahvModel& l = left.cahv();
  const CahvModel& r = right.cahv();
  for (const CahvModel* m : {&l, &r}) {
    if (m->width <= 0 || m->height <= 0) {
      return InvalidArgumentError(std::string(m == &l ? "left" : "right") +
                                  " model has no Dimensions (width height): the raw image size "
                                  "is needed to rectify");
    }
  }
  // Common rotation: H' along the baseline, A' the mean axis orthogonal to it.
  const Eigen::Vector3d b = r.C - l.C;
  if (!(b.norm() > 0.0)) return InvalidArgumentError("the two models share C: zero baseline");
  const Eigen::Vector3d h = b.normalized();
  const Eigen::Vector3d mean_axis = (l.A + r.A).normalized();
  if (std::abs(mean_axis.dot(h)) > std::cos(M_PI / 6)) {
    return UnimplementedError("the baseline is within 30 deg of the viewing axis: only side-by-side "
                              "stereo can be rectified");
  }
  const Eigen::Vector3d a = (mean_axis - mean_axis.dot(h) * h).normalized();
  const Eigen::Vector3d v = a.cross(h);
  const Eigen::Vector3d left_right = (l.H - l.hc() * l.A).normalized();
  if (std::abs(h.dot(left_right)) < std::cos(M_PI / 4)) {
    return UnimplementedError("the baseline is not horizontal in the images: only side-by-side "
                              "stereo can be rectified");
  }
  if (h.dot(left_right) < 0.0) {
    return InvalidArgumentError(
        "the right model's C is not to the right of the left one's (along H): swap the files?");
  }
  CahvStereoRectifier out;
  out.R_rect_world_.row(0) = h.transpose();
  out.R_rect_world_.row(1) = v.transpose();
  out.R_rect_world_.row(2) = a.transpose();
  out.R_rect_rawleft_ = out.R_rect_world_ * RawCameraAxes(l);
  out.raw_left_ = cv::Size(l.width, l.height);
  out.raw_right_ = cv::Size(r.width, r.height);

  Bounds bounds;
  VO_RETURN_IF_ERROR(AddCameraBounds(left, out.R_rect_world_, o, "left", &bounds, true));
  VO_RETURN_IF_ERROR(AddCameraBounds(right, out.R_rect_world_, o, "right", &bounds, false));
  if (!(bounds.right > bounds.left) || !(bounds.bottom > bounds.top)) {
    return InvalidArgumentError("the two models have no common field of view");
  }
  StereoCamera& cam = out.camera_;
  cam.width = o.width > 0 ? o.width : l.width;
  cam.height = o.height > 0 ? o.height : l.height;
  if (IsAlreadyRectified(left, right, out.R_rect_world_, cam.width, cam.height)) {
    // Pass an aligned pinhole pair through exactly (the same bits as its
    // calib.txt): a recomputed focal length differs in the last bit, and
    // the pipeline's matching is not smooth at that level.
    cam.fx = l.hs();
    cam.fy = l.vs();
    cam.cx = l.hc();
    cam.cy = l.vc();
  } else {
    // One focal length per axis in the inputs' mean aspect ratio (vs / hs),
    // large enough that both tangent ranges fit (kValid: the larger focal
    // length, the range shown is inside both) or small enough that both are
    // shown (kAll); the ranges centred. For an aligned pinhole both
    // candidates are its fx and the centre its cx, cy (to the last bit).
    const double aspect = (l.vs() + r.vs()) / (l.hs() + r.hs());
    const double fx_h = (cam.width - 1) / (bounds.right - bounds.left);
    const double fx_v = (cam.height - 1) / (bounds.bottom - bounds.top) / aspect;
    cam.fx = o.coverage == CahvCoverage::kValid ? std::max(fx_h, fx_v) : std::min(fx_h, fx_v);
    cam.fy = aspect * cam.fx;
    cam.cx = 0.5 * (cam.width - 1) - cam.fx * 0.5 * (bounds.left + bounds.right);
    cam.cy = 0.5 * (cam.height - 1) - cam.fy * 0.5 * (bounds.top + bounds.bottom);
  }
  cam.baseline = b.norm();
  VO_RETURN_IF_ERROR(cam.Validate().WithContext("rectified camera"));
  for (CahvModel* m : {&out.rect_left_, &out.rect_right_}) {
    m->C = m == &out.rect_left_ ? l.C : r.C;
    m->A = a;
    m->H = cam.fx * h + cam.cx * a;
    m->V = cam.fy * v + cam.cy * a;
    m->width = cam.width;
    m->height = cam.height;
  }
  BuildMaps(out.rect_left_, out.R_rect_world_, cam, left, o.range_m, &out.map_lx_, &out.map_ly_);
  BuildMaps(out.rect_right_, out.R_rect_world_, cam, right, o.range_m, &out.map_rx_, &out.map_ry_);
  return out;
}

Status CahvStereoRectifier::Rectify(const cv::Mat& raw_left, const cv::Mat& raw_right,
                                    cv::Mat* left, cv::Mat* right) const {
  if (raw_left.empty() || raw_right.empty()) return InvalidArgumentError("empty raw image");
  if (raw_left.type() != CV_8UC1 || raw_right.type() != CV_8UC1) {
    return InvalidArgumentError("raw images must be 8-bit single-channel (CV_8UC1)");
  }
  auto size_text = [](const cv::Size& s) {
    return std::to_string(s.width) + "x" + std::to_string(s.height);
  };
  if (raw_left.size() != raw_left_) {
    return InvalidArgumentError("raw left image " + size_text(raw_left.size()) +
                                " does not match the left model's Dimensions " +
                                size_text(raw_left_));
  }
  if (raw_right.size() != raw_right_) {
    return InvalidArgumentError("raw right image " + size_text(raw_right.size()) +
                                " does not match the right model's Dimensions " +
                                size_text(raw_right_));
  }
  cv::remap(raw_left, *left, map_lx_, map_ly_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(raw_right, *right, map_rx_, map_ry_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return OkStatus();
}

}  // namespace vo
