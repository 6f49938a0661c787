// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/io/kitti.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

#include "io/io_util.h"
#include "vo/camera/cahv_rectifier.h"
#include "vo/io/cahv_file.h"
#include "vo/io/trajectory.h"

namespace vo {
namespace fs = std::filesystem;
using io_internal::ParseNumbers;
using io_internal::Trim;

namespace {
std::string FrameName(int n) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06d.png", n);
  return buf;
}
std::string Fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}
}  // namespace

StatusOr<StereoCamera> ReadKittiCalib(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": cannot open calibration file");
  const std::string name = fs::path(path).filename().string();
  std::vector<double> P0, P1;
  int line0 = 0, line1 = 0;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(line_no);
    const std::size_t colon = t.find(':');
    if (colon == std::string::npos) {
      return InvalidArgumentError(where + ": expected 'KEY: numbers', got '" + t.substr(0, 40) +
                                  "'");
    }
    const std::string key = Trim(t.substr(0, colon));
    if (key != "P0" && key != "P1") continue;  // P2, P3, Tr, R0_rect: not needed
    std::vector<double> v;
    VO_RETURN_IF_ERROR(ParseNumbers(t.substr(colon + 1), where + ": " + key, &v));
    if (v.size() != 12) {
      return InvalidArgumentError(where + ": " + key + " has " + std::to_string(v.size()) +
                                  " numbers, expected 12");
    }
    if (key == "P0") {
      P0 = v;
      line0 = line_no;
    } else {
      P1 = v;
      line1 = line_no;
    }
  }
  if (P0.empty()) return InvalidArgumentError(path + ": no 'P0:' line (left camera projection)");
  if (P1.empty()) return InvalidArgumentError(path + ": no 'P1:' line (right camera projection)");
  const std::string w0 = path + ":" + std::to_string(line0);
  const std::string w1 = path + ":" + std::to_string(line1);
  StereoCamera cam;
  cam.fx = P0[0];
  cam.cx = P0[2];
  cam.fy = P0[5];
  cam.cy = P0[6];
  if (!(cam.fx > 0) || !(cam.fy > 0)) {
    return InvalidArgumentError(w0 + ": P0 focal lengths fx=" + Fmt(cam.fx) + " fy=" +
                                Fmt(cam.fy) + " must be positive");
  }
  auto differs = [](double a, double b) { return std::abs(a - b) > 1e-6 * std::max(1.0, std::abs(a)); };
  if (differs(P1[0], P0[0]) || differs(P1[2], P0[2]) || differs(P1[5], P0[5]) ||
      differs(P1[6], P0[6])) {
    return InvalidArgumentError(w1 + ": P1 intrinsics (fx " + Fmt(P1[0]) + ", cx " + Fmt(P1[2]) +
                                ", fy " + Fmt(P1[5]) + ", cy " + Fmt(P1[6]) +
                                ") differ from P0: not a rectified pair");
  }
  if (std::abs(P0[3]) > 1e-9 * std::abs(P0[0])) {
    return InvalidArgumentError(w0 + ": P0[3] = " + Fmt(P0[3]) +
                                " is not 0: the left camera must be the reference");
  }
  if (P1[3] >= 0.0) {
    return InvalidArgumentError(w1 + ": P1[3] = " + Fmt(P1[3]) +
                                " has the wrong sign: expected P1[3] = -fx * baseline < 0 "
                                "(the right camera at +x of the left one)");
  }
  cam.baseline = -P1[3] / P1[0];
  if (cam.baseline > 5.0) {
    return InvalidArgumentError(w1 + ": baseline -P1[3]/P1[0] = " + Fmt(cam.baseline) +
                                " m is implausible (> 5 m; millimetres instead of metres?)");
  }
  return cam;
}

Status WriteKittiCalib(const std::string& path, const StereoCamera& c) {
  VO_RETURN_IF_ERROR(c.Validate());
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return NotFoundError(path + ": cannot open for writing");
  for (int k = 0; k < 2; ++k) {
    const double tx = k == 0 ? 0.0 : -c.fx * c.baseline;
    std::fprintf(f, "P%d: %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e\n",
                 k, c.fx, 0.0, c.cx, tx, 0.0, c.fy, c.cy, 0.0, 0.0, 0.0, 1.0, 0.0);
  }
  if (std::fclose(f) != 0) return DataLossError(path + ": write failed");
  return OkStatus();
}

std::string KittiSequence::LeftPath(int i) const {
  return (fs::path(dir_) / "image_0" / FrameName(frame_numbers_.at(i))).string();
}
std::string KittiSequence::RightPath(int i) const {
  return (fs::path(dir_) / "image_1" / FrameName(frame_numbers_.at(i))).string();
}

StatusOr<KittiSequence> KittiSequence::Open(const std::string& dir, const KittiOptions& options) {
  return OpenImpl(dir, options, nullptr);
}

StatusOr<KittiSequence> KittiSequence::Open(const std::string& dir, const KittiOptions& options,
                                            std::shared_ptr<const CahvStereoRectifier> rectifier) {
  if (!rectifier) return InvalidArgumentError("KittiSequence::Open: null rectifier");
  return OpenImpl(dir, options, std::move(rectifier));
}

StatusOr<KittiSequence> KittiSequence::OpenWithCahvModels(const std::string& dir,
                                                          const KittiOptions& options,
                                                          const std::string& left_model_path,
                                                          const std::string& right_model_path) {
  VO_ASSIGN_OR_RETURN(CahvFamilyModel left, ReadCahvModelFile(left_model_path));
  VO_ASSIGN_OR_RETURN(CahvFamilyModel right, ReadCahvModelFile(right_model_path));
  auto rectifier = CahvStereoRectifier::Create(left, right);
  if (!rectifier.ok()) {
    return rectifier.status().WithContext(left_model_path + " + " + right_model_path);
  }
  return OpenImpl(dir, options,
                  std::make_shared<const CahvStereoRectifier>(std::move(rectifier).value()));
}

StatusOr<KittiSequence> KittiSequence::OpenImpl(
    const std::string& dir, const KittiOptions& options,
    std::shared_ptr<const CahvStereoRectifier> rectifier) {
  VO_RETURN_IF_ERROR(options.Validate().WithContext("KittiOptions"));
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return NotFoundError(dir + ": sequence folder does not exist");
  const fs::path root(dir);
  for (const char* sub : {"image_0", "image_1"}) {
    if (!fs::is_directory(root / sub, ec)) {
      return NotFoundError((root / sub).string() + ": image folder does not exist");
    }
  }
  KittiSequence seq;
  seq.dir_ = dir;
  if (rectifier) {
    seq.camera_ = rectifier->camera();
    seq.rectifier_ = rectifier;
  } else {
    VO_ASSIGN_OR_RETURN(StereoCamera cam, ReadKittiCalib((root / "calib.txt").string()));
    seq.camera_ = cam;
  }
  // Frames on disk: image_0/NNNNNN.png, numbered 0..n-1 without gaps.
  static const std::regex kName("^[0-9]{6}\\.png$");
  int max_number = -1, count = 0;
  for (const auto& e : fs::directory_iterator(root / "image_0", ec)) {
    const std::string n = e.path().filename().string();
    if (!std::regex_match(n, kName)) continue;
    ++count;
    max_number = std::max(max_number, std::stoi(n.substr(0, 6)));
  }
  if (ec) return DataLossError((root / "image_0").string() + ": cannot list: " + ec.message());
  if (count == 0) return NotFoundError((root / "image_0").string() + ": no NNNNNN.png images");
  const int on_disk = max_number + 1;
  if (count != on_disk) {
    for (int n = 0; n < on_disk; ++n) {
      const fs::path p = root / "image_0" / FrameName(n);
      if (!fs::exists(p, ec)) {
        return NotFoundError(p.string() + ": missing (frames are numbered up to " +
                             std::to_string(max_number) + ")");
      }
    }
  }
  const int last = options.last < 0 ? on_disk - 1 : options.last;
  if (options.first >= on_disk) {
    return OutOfRangeError(dir + ": first = " + std::to_string(options.first) + " but only " +
                           std::to_string(on_disk) + " frames exist");
  }
  if (last >= on_disk) {
    return OutOfRangeError(dir + ": last = " + std::to_string(last) + " but only " +
                           std::to_string(on_disk) + " frames exist");
  }
  for (int n = options.first; n <= last; n += options.step) seq.frame_numbers_.push_back(n);
  for (int i = 0; i < seq.size(); ++i) {
    if (!fs::exists(seq.RightPath(i), ec)) {
      return NotFoundError(seq.RightPath(i) + ": right image missing");
    }
  }
  // Image size from the first selected image.
  {
    cv::Mat first;
    VO_RETURN_IF_ERROR(io_internal::LoadGray8(seq.LeftPath(0), &first));
    if (rectifier) {
      if (first.size() != rectifier->raw_left_size()) {
        return InvalidArgumentError(seq.LeftPath(0) + ": size " + std::to_string(first.cols) + "x" +
                                    std::to_string(first.rows) +
                                    " differs from the left model's Dimensions " +
                                    std::to_string(rectifier->raw_left_size().width) + "x" +
                                    std::to_string(rectifier->raw_left_size().height));
      }
      first = cv::Mat(seq.camera_.height, seq.camera_.width, CV_8UC1);
    }
    seq.camera_.width = first.cols;
    seq.camera_.height = first.rows;
    VO_RETURN_IF_ERROR(seq.camera_.Validate().WithContext(
        (root / "calib.txt").string() + " with image size from " + seq.LeftPath(0)));
  }
  // times.txt (optional): one line per frame on disk.
  const fs::path times_path = root / "times.txt";
  std::vector<double> times;
  if (fs::exists(times_path, ec)) {
    std::ifstream in(times_path);
    std::string line;
    int line_no = 0;
    std::vector<double> v;
    while (std::getline(in, line)) {
      ++line_no;
      const std::string t = Trim(line);
      if (t.empty()) continue;
      const std::string where = times_path.string() + ":" + std::to_string(line_no);
      VO_RETURN_IF_ERROR(ParseNumbers(t, where, &v));
      if (v.size() != 1) {
        return InvalidArgumentError(where + ": " + std::to_string(v.size()) +
                                    " numbers, expected 1 (seconds)");
      }
      times.push_back(v[0]);
    }
    if (static_cast<int>(times.size()) < on_disk) {
      return InvalidArgumentError(times_path.string() + ": " + std::to_string(times.size()) +
                                  " lines for " + std::to_string(on_disk) + " frames");
    }
  }
  for (int n : seq.frame_numbers_) {
    seq.timestamps_.push_back(times.empty() ? 0.1 * n : times[n]);
  }
  // poses.txt (optional): T_cam0_camn per frame on disk.
  const fs::path poses_path = root / "poses.txt";
  if (fs::exists(poses_path, ec)) {
    VO_ASSIGN_OR_RETURN(std::vector<Eigen::Isometry3d> poses,
                        ReadKittiPoses(poses_path.string()));
    if (static_cast<int>(poses.size()) != on_disk) {
      return InvalidArgumentError(poses_path.string() + ": " + std::to_string(poses.size()) +
                                  " poses for " + std::to_string(on_disk) + " frames");
    }
    const Eigen::Isometry3d T_first_cam0 = poses[seq.frame_numbers_[0]].inverse();
    for (int n : seq.frame_numbers_) seq.ground_truth_.push_back(T_first_cam0 * poses[n]);
    if (rectifier) {
      // Motion of the raw left camera, seen from the rectified left camera.
      Eigen::Isometry3d T_rect_raw = Eigen::Isometry3d::Identity();
      T_rect_raw.linear() = rectifier->R_rectleft_rawleft();
      for (Eigen::Isometry3d& T : seq.ground_truth_) T = T_rect_raw * T * T_rect_raw.inverse();
    }
  }
  return seq;
}

StatusOr<StereoFrame> KittiSequence::Read(int i) const {
  if (i < 0 || i >= size()) {
    return OutOfRangeError(dir_ + ": frame " + std::to_string(i) + " outside [0, " +
                           std::to_string(size()) + ")");
  }
  StereoFrame frame;
  frame.index = i;
  frame.timestamp = timestamps_[i];
  const std::string lp = LeftPath(i), rp = RightPath(i);
  VO_RETURN_IF_ERROR(io_internal::LoadGray8(lp, &frame.left));
  VO_RETURN_IF_ERROR(io_internal::LoadGray8(rp, &frame.right));
  if (rectifier_) {
    cv::Mat left, right;
    VO_RETURN_IF_ERROR(rectifier_->Rectify(frame.left, frame.right, &left, &right)
                           .WithContext(lp + " / " + rp));
    frame.left = left;
    frame.right = right;
    return frame;
  }
  auto size_str = [](const cv::Mat& m) {
    return std::to_string(m.cols) + "x" + std::to_string(m.rows);
  };
  if (frame.left.cols != camera_.width || frame.left.rows != camera_.height) {
    return InvalidArgumentError(lp + ": size " + size_str(frame.left) +
                                " differs from the sequence's " + std::to_string(camera_.width) +
                                "x" + std::to_string(camera_.height) + " (first image)");
  }
  if (frame.right.size() != frame.left.size()) {
    return InvalidArgumentError(rp + ": size " + size_str(frame.right) +
                                " differs from the left image " + size_str(frame.left));
  }
  return frame;
}

}  // namespace vo
