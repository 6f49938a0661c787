// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// vo.Pipeline and vo.MotionResult.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "common.h"
#include "vo/config.h"
#include "vo/pipeline.h"

namespace vo {
namespace python {
namespace {

// A Pipeline is not thread-safe and process() runs without the GIL, so each
// one carries a lock: a second thread gets an error instead of a data race.
struct PyPipeline {
  explicit PyPipeline(Pipeline p) : pipeline(std::move(p)) {}
  Pipeline pipeline;
  std::mutex mutex;
  std::int64_t next_index = 0;
};

std::unique_lock<std::mutex> Lock(PyPipeline& p, const char* what) {
  std::unique_lock<std::mutex> lock(p.mutex, std::try_to_lock);
  if (!lock.owns_lock()) {
    throw StatusError(FailedPreconditionError(
        std::string("Pipeline.") + what +
        ": the pipeline is busy in another thread (use one Pipeline per thread)"));
  }
  return lock;
}

std::unique_ptr<PyPipeline> Build(const ConfigNode& root, const py::object& camera,
                                  const std::string& where) {
  PipelineBuilder builder;
  ThrowIfError(builder.FromConfig(root));
  if (!camera.is_none()) builder.SetCamera(camera.cast<StereoCamera>());
  auto p = builder.Build();
  if (!p.ok()) throw StatusError(Status(p.status().code(), where + ": " + p.status().message()));
  return std::make_unique<PyPipeline>(std::move(p).value());
}

MotionResult Process(PyPipeline& self, StereoFrame frame) {
  auto lock = Lock(self, "process");
  frame.index = self.next_index;
  auto r = [&] {
    py::gil_scoped_release release;
    return self.pipeline.Process(frame);
  }();
  MotionResult result = ValueOrThrow(std::move(r));
  ++self.next_index;
  return result;
}

// Per stage kind: implementation, summed ms, input count of the first call,
// output count of the last, calls, and the last non-empty message (the
// columns of stats.csv).
py::dict StageDict(const MotionResult& r) {
  py::dict d;
  for (const StageSummary& s : r.stages) {
    py::str key(s.stage);
    if (!d.contains(key)) {
      py::dict e;
      e["name"] = s.name;
      e["ms"] = 0.0;
      e["input_count"] = s.input_count;
      e["output_count"] = 0;
      e["calls"] = 0;
      e["message"] = "";
      d[key] = e;
    }
    py::dict e = d[key];
    e["ms"] = e["ms"].cast<double>() + s.ms;
    e["output_count"] = s.output_count;
    e["calls"] = e["calls"].cast<int>() + 1;
    if (!s.message.empty()) e["message"] = s.message;
  }
  return d;
}

py::list StageCalls(const MotionResult& r) {
  py::list out;
  for (const StageSummary& s : r.stages) {
    py::dict e;
    e["stage"] = s.stage;
    e["name"] = s.name;
    e["ms"] = s.ms;
    e["input_count"] = s.input_count;
    e["output_count"] = s.output_count;
    e["message"] = s.message;
    out.append(e);
  }
  return out;
}

}  // namespace

void BindPipeline(py::module_& m) {
  py::class_<MotionResult>(m, "MotionResult", R"doc(
The result of Pipeline.process() for one frame.

success: a motion was estimated (False: failure_reason says why, and
T_prev_curr is the fallback motion named by `fallback`). T_prev_curr maps
current-frame points into the previous frame (the pose of the current camera
in the previous camera frame), 4x4 float64; covariance is the 6x6 Sigma of
the right perturbation [dtheta (rad); dt (m)], valid when covariance_valid.
T_world_curr is the pose in the first frame's camera frame.)doc")
      .def_readonly("frame_index", &MotionResult::frame_index, "frame number since the last reset()")
      .def_readonly("success", &MotionResult::success, "a motion was estimated from this frame")
      .def_readonly("failure_reason", &MotionResult::failure_reason, "empty on success")
      .def_property_readonly(
          "T_prev_curr", [](const MotionResult& r) { return PoseMatrix(r.T_prev_curr); },
          "4x4 float64: motion since the previous frame (fallback motion on failure)")
      .def_readonly("covariance", &MotionResult::covariance,
                    "6x6 float64 Sigma over [dtheta (rad); dt (m)], rotation block first")
      .def_readonly("covariance_valid", &MotionResult::covariance_valid,
                    "False: the covariance is unknown")
      .def_readonly("fallback", &MotionResult::fallback,
                    "'', 'prior', 'constant_velocity' or 'identity': the motion used on failure")
      .def_property_readonly(
          "T_world_curr", [](const MotionResult& r) { return PoseMatrix(r.T_world_curr); },
          "4x4 float64: pose of this frame in the first frame's camera frame")
      .def_readonly("world_covariance", &MotionResult::world_covariance,
                    "6x6 float64 Sigma of T_world_curr (same convention): the motions' "
                    "covariances composed along the chain plus the run's common scale error "
                    "(pipeline world_scale_sigma) and rotation rate (world_rotation_sigma)")
      .def_readonly("features", &MotionResult::num_features, "stereo features in this frame")
      .def_readonly("matches", &MotionResult::num_matches, "temporal matches before rejection")
      .def_readonly("inliers", &MotionResult::num_inliers, "matches used in the final fit")
      .def_property_readonly(
          "inlier_track_ids",
          [](const MotionResult& r) {
            py::array_t<std::int64_t> a(static_cast<py::ssize_t>(r.inlier_track_ids.size()));
            std::copy(r.inlier_track_ids.begin(), r.inlier_track_ids.end(), a.mutable_data());
            return a;
          },
          "int64 array: the track ids of the current features used in the final fit, one per "
          "inlier (empty on a failed or first frame)")
      .def_property_readonly(
          "prediction", [](const MotionResult& r) { return std::string(PredictionSourceName(r.prediction)); },
          "the motion hypothesis whose tracking won: 'prior', 'constant_velocity', "
          "'image_motion' or 'zero_motion'")
      .def_readonly("hypotheses_tried", &MotionResult::hypotheses_tried, "0 on a first frame")
      .def_readonly("blur_floor_px", &MotionResult::blur_floor_px,
                    "largest per-axis pixel sigma added for a sharpness change between the "
                    "frames (pipeline blur_floor); 0: none")
      .def_readonly("stationary", &MotionResult::stationary,
                    "True: the fitted translation could not be told from none (pipeline "
                    "stationary_gate); T_prev_curr keeps the rotation, translation zero")
      .def_readonly("total_ms", &MotionResult::total_ms, "wall-clock ms of the frame")
      .def_property_readonly("stages", &StageDict, R"doc(Per stage kind ("detector",
"stereo_matcher", "tracker", "outlier_rejector", "motion_solver"): a dict with
name (implementation), ms (summed over the frame's calls), input_count (first
call), output_count (last call), calls, message (why it produced nothing).)doc")
      .def_property_readonly("stage_calls", &StageCalls,
                             "Every stage call of the frame in order, one dict each.")
      .def("__repr__", [](const MotionResult& r) {
        return "<vo.MotionResult frame " + std::to_string(r.frame_index) +
               (r.success ? " success" : " failed: " + r.failure_reason) + ", inliers " +
               std::to_string(r.num_inliers) + ">";
      });

  py::class_<PyPipeline>(m, "Pipeline", R"doc(
The stereo visual odometry pipeline: detector, stereo matcher, tracker,
outlier rejectors and motion solvers (C++), built from a YAML preset.

    cam = vo.StereoCamera.from_kitti_calib("kitti/06/calib.txt")
    pipe = vo.Pipeline.from_config("configs/best.yaml", cam)
    for frame in vo.KittiSequence("kitti/06"):
        r = pipe.process(frame.left, frame.right, frame.timestamp)
        print(r.success, r.T_prev_curr[:3, 3], r.inliers)
    print(pipe.T_world_curr)

Images are 2-D C-contiguous uint8 numpy arrays of the camera's size, used
without a copy; process() releases the GIL. One Pipeline per thread (a
second thread calling into a busy pipeline gets vo.FailedPreconditionError).
Deterministic: the same frames and config give bit-identical results.)doc")
      .def_static(
          "from_config",
          [](const py::object& path, const py::object& camera) {
            const std::string p = PathString(path);
            return Build(ValueOrThrow(ConfigNode::LoadFile(p)), camera, p);
          },
          py::arg("path"), py::arg("camera") = py::none(),
          R"doc(Builds the pipeline of a YAML preset file (configs/*.yaml) for `camera`
(a vo.StereoCamera; None: the config's `camera:` section). Unknown keys, bad
values and unknown stage names raise with "file: key.path" in the message;
relative plugin paths are resolved against the file's folder.)doc")
      .def_static(
          "from_yaml",
          [](const std::string& text, const py::object& camera) {
            return Build(ValueOrThrow(ConfigNode::LoadString(text, "<yaml>")), camera, "<yaml>");
          },
          py::arg("text"), py::arg("camera") = py::none(),
          "Builds the pipeline of a YAML document given as a string (as from_config).")
      .def(
          "process",
          [](PyPipeline& self, const py::object& left, const py::object& right, double timestamp) {
            StereoFrame f;
            f.left = ImageView(left, "left");
            f.right = ImageView(right, "right");
            f.timestamp = timestamp;
            return Process(self, std::move(f));
          },
          py::arg("left"), py::arg("right"), py::arg("timestamp") = 0.0,
          R"doc(Processes the next stereo pair and returns a vo.MotionResult.

left, right: rectified gray images, 2-D C-contiguous uint8 arrays of the
camera's size (no copy is made). timestamp: seconds; with real timestamps
dropped frames scale the constant-velocity prediction (0 everywhere: no
scaling). The first frame after construction or reset() returns success with
identity motion. Losing track is not an error (success False); a wrong dtype,
shape, size or a non-contiguous array raises ValueError.)doc")
      .def(
          "process",
          [](PyPipeline& self, const DatasetFrame& frame) { return Process(self, frame.frame); },
          py::arg("frame"),
          "Processes a vo.Frame of a dataset (its images, timestamp and motion prior).")
      .def_property_readonly(
          "T_world_curr",
          [](PyPipeline& self) {
            auto lock = Lock(self, "T_world_curr");
            return PoseMatrix(self.pipeline.T_world_curr());
          },
          "4x4 float64: pose of the latest frame in the first frame's camera frame.")
      .def_property_readonly(
          "camera", [](PyPipeline& self) { return self.pipeline.camera(); }, "The vo.StereoCamera.")
      .def_property_readonly(
          "effective_config",
          [](PyPipeline& self) { return self.pipeline.EffectiveConfigYaml(); },
          "Every option, defaults included, as YAML that from_yaml() accepts.")
      .def(
          "reset",
          [](PyPipeline& self) {
            auto lock = Lock(self, "reset");
            self.pipeline.Reset();
            self.next_index = 0;
          },
          "Forgets the sequence: the next frame is a first frame (pose identity).");
}

}  // namespace python
}  // namespace vo
