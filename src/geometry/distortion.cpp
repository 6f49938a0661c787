// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Brown distortion (Johansson 3.3, eqs. 3.10-3.11); see the header for the
// mapping of the thesis' Q1..Q3, L1, L2 onto OpenCV's k1, k2, k3, p1, p2.
#include "vo/geometry/distortion.h"

#include <cmath>
#include <string>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

namespace vo {
namespace {

// Forward model and its 2x2 Jacobian d(x_d)/d(x).
void DistortWithJacobian(const Distortion& d, const Eigen::Vector2d& p,
                         Eigen::Vector2d* out, Eigen::Matrix2d* J) {
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));  // 1+Q1r2+Q2r4+Q3r6
  // Tangential part: L1 = p1, L2 = p2 (eq. 3.10/3.11).
  (*out) << x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x),
      y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y;
  if (J != nullptr) {
    // d(radial)/d(r2)
    const double dradial = d.k1 + r2 * (2.0 * d.k2 + 3.0 * d.k3 * r2);
    const double drdx = 2.0 * x * dradial, drdy = 2.0 * y * dradial;
    (*J)(0, 0) = radial + x * drdx + 2.0 * d.p1 * y + 6.0 * d.p2 * x;
    (*J)(0, 1) = x * drdy + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
    (*J)(1, 0) = y * drdx + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
    (*J)(1, 1) = radial + y * drdy + 6.0 * d.p1 * y + 2.0 * d.p2 * x;
  }
}

}  // namespace

Distortion DistortionFromBrown(double Q1, double Q2, double Q3, double L1, double L2) {
  Distortion d;
  d.k1 = Q1;
  d.k2 = Q2;
  d.k3 = Q3;
  d.p1 = L1;
  d.p2 = L2;
  return d;
}

Eigen::Vector2d DistortNormalized(const Distortion& d, const Eigen::Vector2d& x_ideal) {
  Eigen::Vector2d out;
  DistortWithJacobian(d, x_ideal, &out, nullptr);
  return out;
}

bool UndistortNormalized(const Distortion& d, const Eigen::Vector2d& x_distorted,
                         Eigen::Vector2d* x_ideal, int max_iterations, double tolerance) {
  Eigen::Vector2d x = x_distorted;
  if (d.IsZero()) {
    *x_ideal = x;
    return x.allFinite();
  }
  bool converged = false;
  for (int it = 0; it < max_iterations; ++it) {
    Eigen::Vector2d f;
    Eigen::Matrix2d J;
    DistortWithJacobian(d, x, &f, &J);
    const double det = J.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-12) break;  // fold of the polynomial
    const Eigen::Vector2d step = J.inverse() * (f - x_distorted);
    x -= step;
    if (!x.allFinite()) break;
    if (step.squaredNorm() < tolerance * tolerance) {
      converged = true;
      break;
    }
  }
  *x_ideal = x;
  if (!converged && x.allFinite()) {
    // Accept a non-shrinking final step only if the residual is negligible.
    Eigen::Vector2d f;
    DistortWithJacobian(d, x, &f, nullptr);
    converged = (f - x_distorted).norm() < 1e-12;
  }
  return converged;
}

Eigen::Vector2d DistortPixel(const PinholeCamera& c, const Eigen::Vector2d& uv) {
  const Eigen::Vector2d xn((uv.x() - c.cx) / c.fx, (uv.y() - c.cy) / c.fy);
  const Eigen::Vector2d xd = DistortNormalized(c.distortion, xn);
  return Eigen::Vector2d(c.fx * xd.x() + c.cx, c.fy * xd.y() + c.cy);
}

bool UndistortPixel(const PinholeCamera& c, const Eigen::Vector2d& uv_d, Eigen::Vector2d* uv) {
  const Eigen::Vector2d xd((uv_d.x() - c.cx) / c.fx, (uv_d.y() - c.cy) / c.fy);
  Eigen::Vector2d xn;
  const bool ok = UndistortNormalized(c.distortion, xd, &xn);
  *uv = Eigen::Vector2d(c.fx * xn.x() + c.cx, c.fy * xn.y() + c.cy);
  return ok;
}

Status UndistortPixels(const PinholeCamera& camera,
                       const std::vector<Eigen::Vector2d>& uv_distorted,
                       std::vector<Eigen::Vector2d>* uv_ideal) {
  if (uv_ideal == nullptr) return InvalidArgumentError("UndistortPixels: output is null");
  VO_RETURN_IF_ERROR(camera.Validate("camera"));
  uv_ideal->resize(uv_distorted.size());
  for (std::size_t i = 0; i < uv_distorted.size(); ++i) {
    if (!UndistortPixel(camera, uv_distorted[i], &(*uv_ideal)[i])) {
      return OutOfRangeError("UndistortPixels: point " + std::to_string(i) + " (" +
                             std::to_string(uv_distorted[i].x()) + ", " +
                             std::to_string(uv_distorted[i].y()) +
                             ") does not converge (outside the model's valid field)");
    }
  }
  return OkStatus();
}

Status BuildUndistortMaps(const PinholeCamera& camera, cv::Mat* map_x, cv::Mat* map_y) {
  if (map_x == nullptr || map_y == nullptr) {
    return InvalidArgumentError("BuildUndistortMaps: output is null");
  }
  VO_RETURN_IF_ERROR(camera.Validate("camera"));
  map_x->create(camera.height, camera.width, CV_32FC1);
  map_y->create(camera.height, camera.width, CV_32FC1);
  for (int v = 0; v < camera.height; ++v) {
    float* mx = map_x->ptr<float>(v);
    float* my = map_y->ptr<float>(v);
    for (int u = 0; u < camera.width; ++u) {
      // Output pixel is ideal; its source is the forward (distorting) model.
      const Eigen::Vector2d src = DistortPixel(camera, Eigen::Vector2d(u, v));
      const bool inside = src.allFinite() && src.x() > -1.0 && src.y() > -1.0 &&
                          src.x() < camera.width && src.y() < camera.height;
      mx[u] = inside ? static_cast<float>(src.x()) : -1.0f;
      my[u] = inside ? static_cast<float>(src.y()) : -1.0f;
    }
  }
  return OkStatus();
}

Status UndistortImage(const PinholeCamera& camera, const cv::Mat& distorted,
                      cv::Mat* undistorted) {
  if (undistorted == nullptr) return InvalidArgumentError("UndistortImage: output is null");
  if (distorted.empty() || distorted.type() != CV_8UC1) {
    return InvalidArgumentError("UndistortImage: expected a non-empty CV_8UC1 image");
  }
  if (distorted.cols != camera.width || distorted.rows != camera.height) {
    return InvalidArgumentError("UndistortImage: image is " + std::to_string(distorted.cols) +
                                "x" + std::to_string(distorted.rows) + ", camera is " +
                                std::to_string(camera.width) + "x" +
                                std::to_string(camera.height));
  }
  cv::Mat mx, my;
  VO_RETURN_IF_ERROR(BuildUndistortMaps(camera, &mx, &my));
  try {
    cv::remap(distorted, *undistorted, mx, my, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
              cv::Scalar(0));
  } catch (const cv::Exception& e) {
    return InternalError(std::string("UndistortImage: cv::remap failed: ") + e.what());
  }
  return OkStatus();
}

}  // namespace vo
