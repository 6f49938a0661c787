// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "common.h"

#include <cmath>
#include <map>

#include <Eigen/SVD>

namespace vo {
namespace python {
namespace {

std::map<StatusCode, PyObject*>& ExceptionTypes() {
  static std::map<StatusCode, PyObject*> types;
  return types;
}

PyObject* NewException(py::module_& m, const char* name, const char* doc, py::tuple bases) {
  const std::string qualified = std::string("vo.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(type));  // the module keeps a reference
  return type;
}

std::string Shape(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

}  // namespace

void RegisterExceptions(py::module_& m) {
  py::handle builtins = py::module_::import("builtins");
  auto b = [&](const char* name) { return builtins.attr(name); };
  PyObject* base = NewException(
      m, "Error",
      "Base class of the errors vo raises. str(e) is the vo::Status message, which\n"
      "names what is wrong and where (a file and line, an option and its rule).",
      py::make_tuple(b("Exception")));
  py::handle e(base);
  struct Spec {
    StatusCode code;
    const char* name;
    const char* doc;
    py::tuple bases;
  };
  const Spec specs[] = {
      {StatusCode::kInvalidArgument, "InvalidArgumentError",
       "A value breaks a documented rule (also a ValueError).", py::make_tuple(e, b("ValueError"))},
      {StatusCode::kOutOfRange, "OutOfRangeError", "A value is outside its range (also a ValueError).",
       py::make_tuple(e, b("ValueError"))},
      {StatusCode::kNotFound, "NotFoundError",
       "A file, key or stage name does not exist (also FileNotFoundError and LookupError).",
       py::make_tuple(e, b("FileNotFoundError"), b("LookupError"))},
      {StatusCode::kDataLoss, "DataLossError", "A file is truncated or unreadable (also an OSError).",
       py::make_tuple(e, b("OSError"))},
      {StatusCode::kFailedPrecondition, "FailedPreconditionError",
       "The object is not in a state to do this (also a RuntimeError).",
       py::make_tuple(e, b("RuntimeError"))},
      {StatusCode::kUnimplemented, "UnimplementedError",
       "This build cannot do that (also a NotImplementedError).",
       py::make_tuple(e, b("NotImplementedError"))},
      {StatusCode::kInternal, "InternalError", "A bug in vo (also a RuntimeError).",
       py::make_tuple(e, b("RuntimeError"))},
  };
  for (const Spec& s : specs) ExceptionTypes()[s.code] = NewException(m, s.name, s.doc, s.bases);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const StatusError& err) {
      auto it = ExceptionTypes().find(err.status().code());
      PyObject* type = it != ExceptionTypes().end() ? it->second : PyExc_RuntimeError;
      PyErr_SetString(type, err.status().message().c_str());
    }
  });
}

cv::Mat ImageView(const py::handle& obj, const char* what) {
  const std::string w = what;
  if (!py::isinstance<py::array>(obj)) {
    throw StatusError(InvalidArgumentError(
        w + ": expected a numpy array (H x W, uint8), got " +
        std::string(py::str(obj.get_type().attr("__name__")))));
  }
  auto a = py::reinterpret_borrow<py::array>(obj);
  if (a.dtype().kind() != 'u' || a.itemsize() != 1) {
    throw StatusError(InvalidArgumentError(w + ": dtype " + std::string(py::str(a.dtype())) +
                                           ", expected uint8 (a gray 8-bit image)"));
  }
  if (a.ndim() != 2) {
    throw StatusError(InvalidArgumentError(
        w + ": shape " + Shape(a) + ", expected (height, width) of a gray image" +
        (a.ndim() == 3 ? " (convert colour first, e.g. cv2.cvtColor(img, cv2.COLOR_BGR2GRAY))" : "")));
  }
  if (!(a.flags() & py::array::c_style)) {
    throw StatusError(InvalidArgumentError(
        w + ": the array is not C-contiguous (a strided or transposed view); pass "
            "numpy.ascontiguousarray(" + w + ")"));
  }
  if (a.shape(0) == 0 || a.shape(1) == 0) {
    throw StatusError(InvalidArgumentError(w + ": empty image, shape " + Shape(a)));
  }
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_8UC1,
                 const_cast<void*>(a.data()));
}

py::array ImageToNumpy(const cv::Mat& image) {
  VO_CHECK(image.type() == CV_8UC1);
  auto* keep = new cv::Mat(image);  // shares the buffer; freed with the array
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  return py::array(py::dtype::of<std::uint8_t>(),
                   {static_cast<py::ssize_t>(keep->rows), static_cast<py::ssize_t>(keep->cols)},
                   {static_cast<py::ssize_t>(keep->step[0]), static_cast<py::ssize_t>(1)},
                   keep->data, owner);
}

std::string PathString(const py::handle& path) {
  return py::str(py::module_::import("os").attr("fspath")(path));
}

Eigen::Matrix4d PoseMatrix(const Eigen::Isometry3d& T) { return T.matrix(); }

namespace {

Eigen::Isometry3d PoseFromRows(const double* v, int rows, const std::string& what) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = v[r * 4 + c];
  if (!M.allFinite()) throw StatusError(InvalidArgumentError(what + ": a value is not finite"));
  if (rows == 4 && (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    throw StatusError(InvalidArgumentError(what + ": the last row is not 0 0 0 1"));
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > 1e-3 || R.determinant() < 0) {
    throw StatusError(InvalidArgumentError(what + ": the rotation is not orthonormal (within 1e-3)"));
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  if (err > 1e-12) {  // file precision (KITTI carries ~7 digits): the nearest rotation
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
    T.linear() = svd.matrixU() * svd.matrixV().transpose();
  }
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

}  // namespace

Eigen::Isometry3d PoseFromArray(const py::handle& obj, const std::string& what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || !(a.ndim() == 2 && (a.shape(0) == 4 || a.shape(0) == 3) && a.shape(1) == 4)) {
    throw StatusError(InvalidArgumentError(what + ": expected a 4x4 (or 3x4) pose matrix"));
  }
  return PoseFromRows(a.data(), static_cast<int>(a.shape(0)), what);
}

std::vector<Eigen::Isometry3d> PosesFromArray(const py::handle& obj, const std::string& what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw StatusError(InvalidArgumentError(what + ": expected an array of poses"));
  std::vector<Eigen::Isometry3d> poses;
  int rows = 0;
  if (a.ndim() == 3 && (a.shape(1) == 4 || a.shape(1) == 3) && a.shape(2) == 4) {
    rows = static_cast<int>(a.shape(1));
  } else if (a.ndim() == 2 && a.shape(1) == 12) {
    rows = 3;
  } else {
    throw StatusError(InvalidArgumentError(what + ": shape " + Shape(a) +
                                           ", expected (N, 4, 4), (N, 3, 4) or (N, 12)"));
  }
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    poses.push_back(PoseFromRows(a.data() + i * rows * 4, rows, what + "[" + std::to_string(i) + "]"));
  }
  return poses;
}

py::array_t<double> PosesToNumpy(const std::vector<Eigen::Isometry3d>& poses) {
  py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t{4}, py::ssize_t{4}});
  auto v = out.mutable_unchecked<3>();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Matrix4d M = poses[i].matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) v(static_cast<py::ssize_t>(i), r, c) = M(r, c);
  }
  return out;
}

}  // namespace python
}  // namespace vo
