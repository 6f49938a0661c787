// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Shared by the binding files: vo::Status → Python exceptions, numpy ↔ cv::Mat
// and Eigen conversions, and the Bind…() entry points of each file.
#pragma once

#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "vo/status.h"
#include "vo/types.h"

namespace vo {
namespace python {

namespace py = pybind11;

/// A non-OK vo::Status on its way to Python: the translator registered by
/// RegisterExceptions() raises the exception class of its code with the
/// Status message.
class StatusError : public std::exception {
 public:
  explicit StatusError(Status status) : status_(std::move(status)) {}
  const char* what() const noexcept override { return status_.message().c_str(); }
  const Status& status() const { return status_; }

 private:
  Status status_;
};

inline void ThrowIfError(const Status& s) {
  if (!s.ok()) throw StatusError(s);
}
template <typename T>
T ValueOrThrow(StatusOr<T>&& s) {
  ThrowIfError(s.status());
  return std::move(s).value();
}

/// vo.Error and one subclass per StatusCode, each also a subclass of the
/// matching built-in (InvalidArgument → ValueError, NotFound →
/// FileNotFoundError and LookupError, DataLoss → OSError, …).
void RegisterExceptions(py::module_& m);

/// A 2-D, C-contiguous uint8 numpy array as a cv::Mat header on the same
/// memory (no copy; valid while the array lives). `what` names the argument
/// in messages. Anything else: StatusError (ValueError) saying what to pass.
cv::Mat ImageView(const py::handle& array, const char* what);

/// A CV_8UC1 image as a numpy array sharing its buffer (the array holds a
/// reference to the cv::Mat, no copy).
py::array ImageToNumpy(const cv::Mat& image);

/// 4x4 homogeneous matrix of a pose.
Eigen::Matrix4d PoseMatrix(const Eigen::Isometry3d& T);
/// A 4x4 (or 3x4) array-like as a rigid pose; the rotation must be
/// orthonormal within 1e-3 (re-orthonormalised when off by more
/// than 1e-12), the last row 0 0 0 1.
Eigen::Isometry3d PoseFromArray(const py::handle& array, const std::string& what);
/// Poses from an (N, 4, 4), (N, 3, 4) or (N, 12) array-like, or a list of
/// 4x4 matrices.
std::vector<Eigen::Isometry3d> PosesFromArray(const py::handle& array, const std::string& what);
/// (N, 4, 4) float64 array of poses.
py::array_t<double> PosesToNumpy(const std::vector<Eigen::Isometry3d>& poses);

/// A str or os.PathLike as a path string.
std::string PathString(const py::handle& path);

/// One frame of a dataset (vo.Frame): the stereo pair as the pipeline takes
/// it, and the ground-truth pose when the dataset has one.
struct DatasetFrame {
  StereoFrame frame;
  bool has_ground_truth = false;
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
};

void BindCamera(py::module_& m);
void BindPipeline(py::module_& m);
void BindSequences(py::module_& m);
void BindRun(py::module_& m);

}  // namespace python
}  // namespace vo
