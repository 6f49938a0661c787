// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/camera.h"

#include <cmath>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

namespace vo {
namespace {

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

Status RequirePositive(const std::string& field, double v) {
  if (!std::isfinite(v)) return InvalidArgumentError(field + " = " + Num(v) + " is not finite");
  if (v <= 0.0) return InvalidArgumentError(field + " = " + Num(v) + " must be > 0");
  return OkStatus();
}

Status RequireInside(const std::string& field, double v, int size, const char* dim) {
  if (!std::isfinite(v)) return InvalidArgumentError(field + " = " + Num(v) + " is not finite");
  if (v < 0.0 || v >= size) {
    return InvalidArgumentError(field + " = " + Num(v) + " lies outside the image (" + dim +
                                " = " + std::to_string(size) + ")");
  }
  return OkStatus();
}

}  // namespace

Status StereoCamera::Validate() const {
  if (width <= 0) return InvalidArgumentError("camera.width = " + std::to_string(width) + " must be > 0");
  if (height <= 0) return InvalidArgumentError("camera.height = " + std::to_string(height) + " must be > 0");
  VO_RETURN_IF_ERROR(RequirePositive("camera.fx", fx));
  VO_RETURN_IF_ERROR(RequirePositive("camera.fy", fy));
  VO_RETURN_IF_ERROR(RequirePositive("camera.baseline", baseline));
  VO_RETURN_IF_ERROR(RequireInside("camera.cx", cx, width, "width"));
  VO_RETURN_IF_ERROR(RequireInside("camera.cy", cy, height, "height"));
  return OkStatus();
}

Status StereoCamera::ValidateImages(const cv::Mat& left, const cv::Mat& right) const {
  VO_RETURN_IF_ERROR(Validate());
  if (left.empty()) return InvalidArgumentError("left image is empty");
  if (right.empty()) return InvalidArgumentError("right image is empty");
  if (left.type() != CV_8UC1) {
    return InvalidArgumentError("left image is not 8-bit single-channel (CV_8UC1), type " +
                                std::to_string(left.type()));
  }
  if (right.type() != CV_8UC1) {
    return InvalidArgumentError("right image is not 8-bit single-channel (CV_8UC1), type " +
                                std::to_string(right.type()));
  }
  if (left.size() != right.size()) {
    return InvalidArgumentError("left image " + std::to_string(left.cols) + "x" +
                                std::to_string(left.rows) + " and right image " +
                                std::to_string(right.cols) + "x" + std::to_string(right.rows) +
                                " differ in size");
  }
  if (left.cols != width || left.rows != height) {
    return InvalidArgumentError("image size " + std::to_string(left.cols) + "x" +
                                std::to_string(left.rows) + " does not match the calibration " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  return OkStatus();
}

Eigen::Vector2d StereoCamera::ProjectLeft(const Eigen::Vector3d& p) const {
  return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
}

Eigen::Vector2d StereoCamera::ProjectRight(const Eigen::Vector3d& p) const {
  return {fx * (p.x() - baseline) / p.z() + cx, fy * p.y() / p.z() + cy};
}

bool StereoCamera::Triangulate(const Eigen::Vector2d& left, const Eigen::Vector2d& right,
                               Eigen::Vector3d* p) const {
  const double d = left.x() - right.x();
  if (!(d > 0.0)) return false;
  const double z = fx * baseline / d;
  const double v = 0.5 * (left.y() + right.y());
  *p = {(left.x() - cx) * z / fx, (v - cy) * z / fy, z};
  return true;
}

Eigen::Matrix3d StereoCamera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Matrix<double, 3, 4> StereoCamera::ProjectionLeft() const {
  Eigen::Matrix<double, 3, 4> p;
  p.leftCols<3>() = K();
  p.col(3).setZero();
  return p;
}

Eigen::Matrix<double, 3, 4> StereoCamera::ProjectionRight() const {
  Eigen::Matrix<double, 3, 4> p;
  p.leftCols<3>() = K();
  p.col(3) = K() * Eigen::Vector3d(-baseline, 0, 0);
  return p;
}

Eigen::Matrix3d StereoCamera::FundamentalLeftRight() const {
  // F = [e']x P' P+ (Hartley-Zisserman 9.1; Johansson 3.7.2), with e' = P' C
  // and C = (0,0,0,1) the left centre.
  const Eigen::Matrix<double, 3, 4> P = ProjectionLeft();
  const Eigen::Matrix<double, 3, 4> Pr = ProjectionRight();
  const Eigen::Vector3d e = Pr.col(3);
  Eigen::Matrix3d ex;
  ex << 0, -e.z(), e.y(), e.z(), 0, -e.x(), -e.y(), e.x(), 0;
  const Eigen::Matrix<double, 4, 3> P_pinv =
      P.transpose() * (P * P.transpose()).inverse();
  return ex * Pr * P_pinv;
}

bool Distortion::IsZero() const {
  return k1 == 0.0 && k2 == 0.0 && p1 == 0.0 && p2 == 0.0 && k3 == 0.0;
}

Status PinholeCamera::Validate(const std::string& which) const {
  StereoCamera as_stereo;  // reuse the checks of the shared fields
  as_stereo.fx = fx;
  as_stereo.fy = fy;
  as_stereo.cx = cx;
  as_stereo.cy = cy;
  as_stereo.baseline = 1.0;
  as_stereo.width = width;
  as_stereo.height = height;
  Status s = as_stereo.Validate();
  if (!s.ok()) {
    std::string m = s.message();
    const std::string prefix = "camera.";
    if (m.rfind(prefix, 0) == 0) m = which + "." + m.substr(prefix.size());
    return InvalidArgumentError(m);
  }
  for (double k : {distortion.k1, distortion.k2, distortion.p1, distortion.p2, distortion.k3}) {
    if (!std::isfinite(k)) return InvalidArgumentError(which + ".distortion has a non-finite coefficient");
  }
  return OkStatus();
}

Status CalibratedStereo::Validate() const {
  VO_RETURN_IF_ERROR(left.Validate("left"));
  VO_RETURN_IF_ERROR(right.Validate("right"));
  if (left.width != right.width || left.height != right.height) {
    return InvalidArgumentError("left (" + std::to_string(left.width) + "x" +
                                std::to_string(left.height) + ") and right (" +
                                std::to_string(right.width) + "x" + std::to_string(right.height) +
                                ") image sizes differ");
  }
  if (!T_right_left.matrix().allFinite()) return InvalidArgumentError("T_right_left is not finite");
  const Eigen::Matrix3d R = T_right_left.linear();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
    return InvalidArgumentError("T_right_left rotation is not a proper rotation matrix");
  }
  const double b = T_right_left.translation().norm();
  if (!(b > 0.0)) return InvalidArgumentError("T_right_left translation (baseline) is zero");
  return OkStatus();
}

StatusOr<StereoRectifier> StereoRectifier::Create(const CalibratedStereo& calib) {
  VO_RETURN_IF_ERROR(calib.Validate());
  auto to_cv = [](const PinholeCamera& c, cv::Mat* K, cv::Mat* D) {
    *K = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    *D = (cv::Mat_<double>(1, 5) << c.distortion.k1, c.distortion.k2, c.distortion.p1,
          c.distortion.p2, c.distortion.k3);
  };
  cv::Mat K1, D1, K2, D2;
  to_cv(calib.left, &K1, &D1);
  to_cv(calib.right, &K2, &D2);
  cv::Mat R, T;
  Eigen::Matrix3d Re = calib.T_right_left.linear();
  Eigen::Vector3d te = calib.T_right_left.translation();
  cv::eigen2cv(Re, R);
  cv::eigen2cv(te, T);
  const cv::Size size(calib.left.width, calib.left.height);
  cv::Mat R1, R2, P1, P2, Q;
  try {
    cv::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q,
                      cv::CALIB_ZERO_DISPARITY, 0.0, size);
  } catch (const cv::Exception& e) {
    return InvalidArgumentError(std::string("stereoRectify failed: ") + e.what());
  }
  // After rectification both cameras share K; the right one is shifted along x.
  if (std::abs(P2.at<double>(1, 3)) > 1e-6 * std::abs(P2.at<double>(0, 3))) {
    return UnimplementedError(
        "calibration rectifies to vertical stereo; only horizontal rigs are supported");
  }
  StereoRectifier r;
  r.raw_size_ = size;
  r.camera_.fx = P1.at<double>(0, 0);
  r.camera_.fy = P1.at<double>(1, 1);
  r.camera_.cx = P1.at<double>(0, 2);
  r.camera_.cy = P1.at<double>(1, 2);
  r.camera_.baseline = -P2.at<double>(0, 3) / P2.at<double>(0, 0);
  r.camera_.width = size.width;
  r.camera_.height = size.height;
  if (r.camera_.baseline <= 0) {
    return InvalidArgumentError(
        "rectified baseline is not positive: the right camera must be to the right of the "
        "left one (check the sign of T_right_left)");
  }
  VO_RETURN_IF_ERROR(r.camera_.Validate().WithContext("rectified camera"));
  cv::cv2eigen(R1, r.R_left_);
  cv::initUndistortRectifyMap(K1, D1, R1, P1, size, CV_32FC1, r.map_lx_, r.map_ly_);
  cv::initUndistortRectifyMap(K2, D2, R2, P2, size, CV_32FC1, r.map_rx_, r.map_ry_);
  return r;
}

Status StereoRectifier::Rectify(const cv::Mat& raw_left, const cv::Mat& raw_right,
                                cv::Mat* left, cv::Mat* right) const {
  if (raw_left.empty() || raw_right.empty()) return InvalidArgumentError("empty raw image");
  if (raw_left.type() != CV_8UC1 || raw_right.type() != CV_8UC1) {
    return InvalidArgumentError("raw images must be 8-bit single-channel (CV_8UC1)");
  }
  if (raw_left.size() != raw_size_ || raw_right.size() != raw_size_) {
    return InvalidArgumentError("raw image size does not match the calibration " +
                                std::to_string(raw_size_.width) + "x" +
                                std::to_string(raw_size_.height));
  }
  cv::remap(raw_left, *left, map_lx_, map_ly_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(raw_right, *right, map_rx_, map_ry_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return OkStatus();
}

}  // namespace vo
