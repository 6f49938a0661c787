// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// vo.run: vo::RunSequence (what the vo_run program does) from Python.
#include <string>
#include <vector>

#include "common.h"
#include "vo/app/run.h"

namespace vo {
namespace python {
namespace {

std::string OptionalPath(const py::object& p) { return p.is_none() ? std::string() : PathString(p); }

py::dict SummaryDict(const RunSummary& s, const RunOptions& o) {
  py::dict d;
  d["frames"] = s.frames;
  d["failed"] = s.failed;
  d["unusable"] = s.unusable;
  d["mean_ms"] = s.mean_ms;
  d["mean_inliers"] = s.mean_inliers;
  d["stopped"] = s.stopped;
  d["stop_reason"] = s.stop_reason;
  d["warnings"] = s.warnings;
  d["T_world_cam"] = PosesToNumpy(s.T_world_cam);
  // eval.json's content (vo_eval --json keys plus the motion NEES), or None.
  d["eval"] = s.evaluated ? py::module_::import("json").attr("loads")(s.eval_json) : py::none();
  d["out"] = o.out.empty() ? py::object(py::none()) : py::object(py::str(o.out));
  return d;
}

py::dict Run(const py::object& config, const py::object& kitti, const py::object& euroc,
             const py::object& simulate, const py::object& out, const py::object& first,
             const py::object& last, int step, const py::object& frames, int seed, double noise,
             double blur, double gain_jitter, bool imu_prior, double gyro_bias_from_first,
             const py::object& lengths, bool stop_on_bad_frame, const py::object& prior,
             const py::object& prior_frame, double prior_sigma_t, double prior_sigma_floor,
             double prior_sigma_r) {
  RunOptions o;
  o.config = PathString(config);
  o.kitti = OptionalPath(kitti);
  o.euroc = OptionalPath(euroc);
  o.simulate = simulate.is_none() ? std::string() : simulate.cast<std::string>();
  o.out = OptionalPath(out);
  o.first = first.is_none() ? 0 : first.cast<int>();
  o.last = last.is_none() ? -1 : last.cast<int>();
  o.step = step;
  o.frames = frames.is_none() ? -1 : frames.cast<int>();
  o.seed = seed;
  o.noise = noise;
  o.blur = blur;
  o.gain_jitter = gain_jitter;
  o.imu_prior = imu_prior;
  o.gyro_bias_seconds = gyro_bias_from_first;
  if (!lengths.is_none()) o.lengths = lengths.cast<std::vector<double>>();
  o.stop_on_bad_frame = stop_on_bad_frame;
  o.prior = OptionalPath(prior);
  o.prior_frame = OptionalPath(prior_frame);
  o.prior_sigma.translation_sigma_fraction = prior_sigma_t;
  o.prior_sigma.translation_sigma_floor_m = prior_sigma_floor;
  o.prior_sigma.rotation_sigma_deg = prior_sigma_r;
  auto r = [&] {
    py::gil_scoped_release release;
    return RunSequence(o);
  }();
  return SummaryDict(ValueOrThrow(std::move(r)), o);
}

}  // namespace

void BindRun(py::module_& m) {
  m.def("run", &Run, py::arg("config"), py::arg("kitti") = py::none(),
        py::arg("euroc") = py::none(), py::arg("simulate") = py::none(),
        py::arg("out") = py::none(), py::arg("first") = py::none(), py::arg("last") = py::none(),
        py::arg("step") = 1, py::kw_only(), py::arg("frames") = py::none(), py::arg("seed") = 1,
        py::arg("noise") = 0.0, py::arg("blur") = 0.0, py::arg("gain_jitter") = 0.0,
        py::arg("imu_prior") = false, py::arg("gyro_bias_from_first") = 0.0,
        py::arg("lengths") = py::none(), py::arg("stop_on_bad_frame") = false,
        py::arg("prior") = py::none(), py::arg("prior_frame") = py::none(),
        py::arg("prior_sigma_t") = PlatformPriorOptions().translation_sigma_fraction,
        py::arg("prior_sigma_floor") = PlatformPriorOptions().translation_sigma_floor_m,
        py::arg("prior_sigma_r") = PlatformPriorOptions().rotation_sigma_deg,
        R"doc(Runs a preset on a sequence: what the vo_run program does, with the same files.

config: preset YAML path. One of kitti (folder), euroc (folder) or simulate
(scenario name; none given: "drive"). out: output folder (created) receiving
config.yaml, trajectory_kitti.txt, trajectory_tum.txt, stats.csv and, with
ground truth, ground_truth_kitti.txt, eval.json, trajectory.png, errors.png;
None writes nothing. first/last/step: frame range (last inclusive).
Keyword-only: frames, seed, noise, blur, gain_jitter (synthetic), imu_prior,
gyro_bias_from_first (EuRoC), lengths (evaluation segments, metres),
stop_on_bad_frame (end at the first unusable frame instead of skipping it),
prior (the platform's dead-reckoned poses, KITTI format, one per frame of the
data set; "scenario" with simulate="rover_slip"), prior_frame
(T_platform_camera, one KITTI line), prior_sigma_t (fraction of the
distance), prior_sigma_floor (m), prior_sigma_r (deg per frame): vo_run's
--prior options.

Returns the summary: {"frames", "failed", "unusable", "mean_ms",
"mean_inliers", "stopped", "stop_reason", "warnings", "T_world_cam" (N, 4, 4),
"eval" (eval.json's content or None), "out"}. Bad options, config or data
raise before any frame runs. The GIL is released while it runs.)doc");
}

}  // namespace python
}  // namespace vo
