// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// vo.Frame, vo.KittiSequence, vo.EurocSequence: the dataset readers of
// include/vo/io as Python sequences of frames.
#include <string>
#include <vector>

#include "common.h"
#include "vo/io/euroc.h"
#include "vo/io/kitti.h"

namespace vo {
namespace python {
namespace {

// i in [-n, n) → [0, n); IndexError otherwise.
int Index(py::ssize_t i, int n) {
  if (i < 0) i += n;
  if (i < 0 || i >= n) throw py::index_error("frame index out of range");
  return static_cast<int>(i);
}

template <typename Seq>
DatasetFrame ReadFrame(const Seq& seq, int i) {
  auto r = [&] {
    py::gil_scoped_release release;
    return seq.Read(i);
  }();
  DatasetFrame f;
  f.frame = ValueOrThrow(std::move(r));
  const auto& gt = seq.ground_truth();
  if (static_cast<int>(gt.size()) == seq.size()) {
    f.has_ground_truth = true;
    f.T_world_cam = gt[static_cast<std::size_t>(i)];
  }
  return f;
}

py::object GroundTruth(const std::vector<Eigen::Isometry3d>& gt, int n) {
  if (static_cast<int>(gt.size()) != n) return py::none();
  return PosesToNumpy(gt);
}

// The members every dataset class has: len, indexing (which also makes
// `for frame in seq` work: iteration stops at IndexError), camera, ground truth.
template <typename Seq>
void BindSequenceCommon(py::class_<Seq>& c) {
  c.def("__len__", &Seq::size, "Number of frames.")
      .def(
          "__getitem__",
          [](const Seq& s, py::ssize_t i) { return ReadFrame(s, Index(i, s.size())); },
          py::arg("i"),
          "Reads frame i (negative counts from the end) as a vo.Frame; an unreadable\n"
          "image raises (vo.DataLossError, vo.NotFoundError, ...) naming the file.")
      .def_property_readonly("camera", &Seq::camera, "The rectified vo.StereoCamera of the images.")
      .def_property_readonly(
          "ground_truth", [](const Seq& s) { return GroundTruth(s.ground_truth(), s.size()); },
          "(N, 4, 4) float64 T_world_cam per frame (world = the first frame's camera), or None.");
}

}  // namespace

void BindSequences(py::module_& m) {
  py::class_<DatasetFrame>(m, "Frame", R"doc(
One stereo frame of a dataset: left and right rectified gray images (uint8
numpy arrays sharing the reader's memory), timestamp (seconds), index, and
T_world_cam (4x4 ground truth, or None). Unpacks as
`left, right, timestamp, T_world_cam = frame`.)doc")
      .def_property_readonly(
          "left", [](const DatasetFrame& f) { return ImageToNumpy(f.frame.left); },
          "left image, (height, width) uint8")
      .def_property_readonly(
          "right", [](const DatasetFrame& f) { return ImageToNumpy(f.frame.right); },
          "right image, (height, width) uint8")
      .def_property_readonly(
          "timestamp", [](const DatasetFrame& f) { return f.frame.timestamp; }, "seconds")
      .def_property_readonly(
          "index", [](const DatasetFrame& f) { return f.frame.index; }, "frame number in the sequence")
      .def_property_readonly(
          "T_world_cam",
          [](const DatasetFrame& f) -> py::object {
            if (!f.has_ground_truth) return py::none();
            return py::cast(PoseMatrix(f.T_world_cam));
          },
          "4x4 float64 ground-truth pose, or None")
      .def_property_readonly(
          "has_prior", [](const DatasetFrame& f) { return f.frame.prior.valid; },
          "the frame carries a motion prior (EuRoC gyro, imu_prior=True)")
      .def("__iter__",
           [](const py::object& self) {
             return py::iter(py::make_tuple(self.attr("left"), self.attr("right"),
                                            self.attr("timestamp"), self.attr("T_world_cam")));
           })
      .def("__repr__", [](const DatasetFrame& f) {
        return "<vo.Frame " + std::to_string(f.frame.index) + " t=" + std::to_string(f.frame.timestamp) +
               " " + std::to_string(f.frame.left.cols) + "x" + std::to_string(f.frame.left.rows) + ">";
      });

  py::class_<KittiSequence> kitti(m, "KittiSequence", R"doc(
A KITTI odometry folder: image_0/NNNNNN.png (left), image_1/ (right),
calib.txt, optional poses.txt (ground truth) and times.txt.

    seq = vo.KittiSequence("kitti/06", first=0, last=49, step=1)
    len(seq), seq.camera, seq.ground_truth
    for left, right, t, T_world_cam in seq: ...

Opening checks the calibration, that both images of every selected frame
exist, and the line counts of poses.txt and times.txt; errors name the file.)doc");
  kitti.def(py::init([](const py::object& dir, int first, int last, int step) {
              KittiOptions o;
              o.first = first;
              o.last = last;
              o.step = step;
              ThrowIfError(o.Validate());
              return ValueOrThrow(KittiSequence::Open(PathString(dir), o));
            }),
            py::arg("dir"), py::kw_only(), py::arg("first") = 0, py::arg("last") = -1,
            py::arg("step") = 1,
            "first/last: frame numbers on disk (last inclusive, -1 = the last); step >= 1.")
      .def_property_readonly("timestamps", &KittiSequence::timestamps, "seconds per frame")
      .def_property_readonly("dir", &KittiSequence::dir)
      .def("left_path", &KittiSequence::LeftPath, py::arg("i"), "path of frame i's left image")
      .def("right_path", &KittiSequence::RightPath, py::arg("i"), "path of frame i's right image");
  BindSequenceCommon(kitti);

  py::class_<EurocSequence> euroc(m, "EurocSequence", R"doc(
An EuRoC / ASL folder (mav0/cam0, mav0/cam1, optional imu0 and ground truth);
frames are undistorted and rectified (camera is the rectified one).
Timestamps are the files' (seconds since the epoch); `warnings` lists skipped
rows. imu_prior=True attaches the gyro rotation prior to each frame (used by
Pipeline.process(frame)).)doc");
  euroc.def(py::init([](const py::object& dir, bool imu_prior) {
              EurocOptions o;
              o.imu_prior = imu_prior;
              return ValueOrThrow(EurocSequence::Open(PathString(dir), o));
            }),
            py::arg("dir"), py::kw_only(), py::arg("imu_prior") = false)
      .def_property_readonly("warnings", &EurocSequence::warnings)
      .def_property_readonly("has_imu", &EurocSequence::has_imu)
      .def_property_readonly("timestamps", [](const EurocSequence& s) {
        std::vector<double> t;
        for (int i = 0; i < s.size(); ++i) t.push_back(1e-9 * static_cast<double>(s.timestamp_ns(i)));
        return t;
      }, "seconds per frame");
  BindSequenceCommon(euroc);
}

}  // namespace python
}  // namespace vo
