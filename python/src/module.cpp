// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The extension module vo._vo (re-exported by python/vo/__init__.py): the
// exceptions, StereoCamera, the stage registries, plugins and evaluation.
// Pipeline and MotionResult: pipeline.cpp; datasets: sequences.cpp; vo.run:
// run.cpp.
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common.h"
#include "vo/camera.h"
#include "vo/detector.h"
#include "vo/eval/consistency.h"
#include "vo/eval/metrics.h"
#include "vo/io/kitti.h"
#include "vo/io/trajectory.h"
#include "vo/motion_solver.h"
#include "vo/outlier_rejector.h"
#include "vo/plugin.h"
#include "vo/registry.h"
#include "vo/stereo_matcher.h"
#include "vo/tracker.h"

namespace vo {
namespace python {
namespace {

// The image size of a KITTI folder's first left image, when calib.txt sits in
// one (image_0/000000.png beside it).
bool KittiImageSize(const std::string& calib_path, int* width, int* height) {
  const auto slash = calib_path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : calib_path.substr(0, slash);
  cv::Mat img;
  try {
    img = cv::imread(dir + "/image_0/000000.png", cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    return false;
  }
  if (img.empty()) return false;
  *width = img.cols;
  *height = img.rows;
  return true;
}

StereoCamera CameraFromKittiCalib(const py::object& path, py::object width, py::object height) {
  const std::string p = PathString(path);
  StereoCamera cam = ValueOrThrow(ReadKittiCalib(p));
  if (!width.is_none() || !height.is_none()) {
    if (width.is_none() || height.is_none()) {
      throw StatusError(InvalidArgumentError("from_kitti_calib: give both width and height, or neither"));
    }
    cam.width = width.cast<int>();
    cam.height = height.cast<int>();
  } else if (!KittiImageSize(p, &cam.width, &cam.height)) {
    throw StatusError(InvalidArgumentError(
        p + ": calib.txt has no image size and there is no image_0/000000.png beside it; pass "
            "width= and height="));
  }
  ThrowIfError(cam.Validate().WithContext(p));
  return cam;
}

std::vector<Eigen::Isometry3d> PosesFrom(const py::handle& obj, TrajectoryFormat format,
                                         const char* what, std::vector<double>* timestamps) {
  if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) {
    Trajectory t = ValueOrThrow(ReadTrajectory(PathString(obj), format));
    *timestamps = t.timestamps;
    return t.poses;
  }
  std::vector<Eigen::Isometry3d> poses = PosesFromArray(obj, what);
  timestamps->clear();
  for (std::size_t i = 0; i < poses.size(); ++i) timestamps->push_back(static_cast<double>(i));
  return poses;
}

py::dict Evaluate(const py::object& gt_obj, const py::object& est_obj, const std::string& format,
                  py::object lengths, int start_step, const std::string& normalize, bool rebase,
                  double max_dt) {
  const TrajectoryFormat fmt = ValueOrThrow(ParseTrajectoryFormat(format));
  eval::EvalOptions options;
  if (!lengths.is_none()) options.segment_lengths_m = lengths.cast<std::vector<double>>();
  options.start_step = start_step;
  options.normalize = normalize;
  options.rebase = rebase;
  ThrowIfError(options.Validate());
  std::vector<double> t_gt, t_est;
  std::vector<Eigen::Isometry3d> gt = PosesFrom(gt_obj, fmt, "gt", &t_gt);
  std::vector<Eigen::Isometry3d> est = PosesFrom(est_obj, fmt, "est", &t_est);
  if (fmt == TrajectoryFormat::kTum) {
    std::vector<Eigen::Isometry3d> g, e;
    ThrowIfError(eval::AssociateByTime(t_gt, gt, t_est, est, max_dt, &g, &e));
    gt = std::move(g);
    est = std::move(e);
  } else if (gt.size() != est.size()) {
    throw StatusError(InvalidArgumentError("gt has " + std::to_string(gt.size()) +
                                           " poses but est has " + std::to_string(est.size()) +
                                           " (KITTI trajectories must list the same frames)"));
  }
  auto r = [&] {
    py::gil_scoped_release release;
    return eval::Evaluate(gt, est, options);
  }();
  const eval::Evaluation e = ValueOrThrow(std::move(r));
  // As vo_eval: a KITTI estimate file with vo_run's covariance files beside it
  // is also checked against them (motion_covariance, world_covariance).
  std::string members;
  if (fmt == TrajectoryFormat::kKitti &&
      (py::isinstance<py::str>(est_obj) || py::hasattr(est_obj, "__fspath__"))) {
    const eval::CovarianceFiles files = eval::FindCovarianceFiles(PathString(est_obj));
    members = ValueOrThrow(eval::CheckCovarianceFiles(gt, est, files)).json_members;
  }
  // The same keys and values as `vo_eval --json` (its JSON text, parsed).
  return py::module_::import("json").attr("loads")(
      eval::AddJsonMembers(eval::EvaluationToJson(e), members));
}

py::dict Stages() {
  py::dict d;
  d["detector"] = Registry<Detector>::Names();
  d["stereo_matcher"] = Registry<StereoMatcher>::Names();
  d["tracker"] = Registry<Tracker>::Names();
  d["outlier_rejector"] = Registry<OutlierRejector>::Names();
  d["motion_solver"] = Registry<MotionSolver>::Names();
  return d;
}

}  // namespace

void BindCamera(py::module_& m) {
  py::class_<StereoCamera>(m, "StereoCamera", R"doc(
A rectified pinhole stereo pair: both cameras share fx, fy, cx, cy (pixels);
the right camera sits at x = +baseline (metres) in the left camera frame;
images are width x height pixels. Disparity d = u_left - u_right = fx b / Z.

    cam = vo.StereoCamera(fx=718.856, fy=718.856, cx=607.19, cy=185.22,
                          baseline=0.537, width=1241, height=376)
    cam = vo.StereoCamera.from_kitti_calib("kitti/06/calib.txt")

Construction validates every field (ValueError naming the field).)doc")
      .def(py::init([](double fx, double fy, double cx, double cy, double baseline, int width,
                       int height) {
             StereoCamera c;
             c.fx = fx;
             c.fy = fy;
             c.cx = cx;
             c.cy = cy;
             c.baseline = baseline;
             c.width = width;
             c.height = height;
             ThrowIfError(c.Validate());
             return c;
           }),
           py::kw_only(), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
           py::arg("baseline"), py::arg("width"), py::arg("height"),
           "All keyword arguments: focal lengths and principal point in pixels, baseline in\n"
           "metres (> 0), image size in pixels.")
      .def_static("from_kitti_calib", &CameraFromKittiCalib, py::arg("path"),
                  py::arg("width") = py::none(), py::arg("height") = py::none(),
                  R"doc(The rectified camera of a KITTI calib.txt (P0 and P1 lines:
fx = P0[0], cx = P0[2], fy = P0[5], cy = P0[6], baseline = -P1[3] / P1[0]).
calib.txt has no image size: pass width and height, or they are read from
image_0/000000.png beside calib.txt. Errors name the file and line.)doc")
      .def_readonly("fx", &StereoCamera::fx, "focal length x, pixels")
      .def_readonly("fy", &StereoCamera::fy, "focal length y, pixels")
      .def_readonly("cx", &StereoCamera::cx, "principal point x, pixels")
      .def_readonly("cy", &StereoCamera::cy, "principal point y, pixels")
      .def_readonly("baseline", &StereoCamera::baseline, "metres; the right camera is at +x")
      .def_readonly("width", &StereoCamera::width, "image columns")
      .def_readonly("height", &StereoCamera::height, "image rows")
      .def_property_readonly("K", &StereoCamera::K, "3x3 intrinsic matrix")
      .def("__eq__", [](const StereoCamera& a, const StereoCamera& b) {
        return a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy &&
               a.baseline == b.baseline && a.width == b.width && a.height == b.height;
      })
      .def("__repr__", [](const StereoCamera& c) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "vo.StereoCamera(fx=%.10g, fy=%.10g, cx=%.10g, cy=%.10g, baseline=%.10g, "
                      "width=%d, height=%d)",
                      c.fx, c.fy, c.cx, c.cy, c.baseline, c.width, c.height);
        return std::string(buf);
      });
}

}  // namespace python
}  // namespace vo

PYBIND11_MODULE(_vo, m) {
  namespace py = pybind11;
  using namespace vo::python;
  m.doc() = "vo: stereo visual odometry (C++ core; see the package docstring of vo).";
  RegisterExceptions(m);
  // Types before the functions that name them, so signatures read vo.Frame.
  BindCamera(m);
  BindSequences(m);
  BindPipeline(m);
  BindRun(m);
  m.def("stages", &Stages, R"doc(The registered stage implementations per kind, sorted:
{"detector": [...], "stereo_matcher": [...], "tracker": [...],
 "outlier_rejector": [...], "motion_solver": [...]}. Plugins loaded by
load_plugin() or by a config's `plugins:` list appear here too.)doc");
  m.def(
      "load_plugin",
      [](const py::object& path) { ThrowIfError(vo::LoadPlugin(PathString(path))); },
      py::arg("path"), R"doc(Loads a stage plugin (a shared library with vo_plugin_info, see
docs/plugins.md) and registers its stages, as a config's `plugins:` list does.
Loading the same path twice is a no-op. Errors name the file and the reason
(missing, no vo_plugin_info, API version mismatch).)doc");
  m.def("loaded_plugins", &vo::LoadedPlugins, "Paths of the plugins loaded so far.");
  m.def(
      "evaluate", &Evaluate, py::arg("gt"), py::arg("est"), py::kw_only(),
      py::arg("format") = "kitti", py::arg("lengths") = py::none(), py::arg("start_step") = 1,
      py::arg("normalize") = "actual", py::arg("rebase") = false, py::arg("max_dt") = 0.01,
      R"doc(Trajectory accuracy of `est` against ground truth `gt`, the metrics of
`vo_eval --json` with the same keys (frames, path_m, segment_lengths_m,
num_segments, t_err_pct, r_err_deg_per_m, t_err_pct_by_length,
r_err_deg_per_m_by_length, ate_rmse_m, ate_rmse_aligned_m, rpe_t_rmse_m,
rpe_r_rmse_deg, endpoint_err_pct, endpoint_err_pct_xyz); NaN is None. When
est is a KITTI file with vo_run's covariance.txt / covariance_world.txt (and
stats.csv) beside it, also motion_covariance / world_covariance: mean NEES,
its 95 % band, shares of frames beyond 3 and 5 sigma per axis.

gt, est: trajectory file paths (format "kitti" or "tum"; TUM files are
associated by timestamp within max_dt seconds) or arrays of T_world_cam poses,
shape (N, 4, 4), (N, 3, 4) or (N, 12), same frames. lengths: KITTI segment
lengths in metres (default automatic); start_step: frames between segment
starts; normalize: "actual" or "nominal"; rebase: re-base both to their first
pose.)doc");
  m.def(
      "set_num_threads", [](int n) { cv::setNumThreads(n); }, py::arg("n"),
      "OpenCV's worker threads inside the stages (cv::setNumThreads; 0 = sequential).\n"
      "The C++ benchmarks use 1.");
}
