// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// KITTI odometry layout reader (and a writer for the calibration, used by the
// simulator): image_0/NNNNNN.png (left), image_1/NNNNNN.png (right), calib.txt
// (P0, P1: 3x4 rectified projections), optional poses.txt (12 numbers per line,
// T_cam0_cami) and optional times.txt (seconds).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vo/camera.h"
#include "vo/config.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {

class CahvStereoRectifier;
struct CahvRectifyOptions;

struct KittiOptions {
  int first = 0;  ///< first frame number to read, >= 0
  int last = -1;  ///< last frame number (inclusive); -1 = the last frame on disk; else >= first
  int step = 1;   ///< read every step-th frame, >= 1
  template <class V>
  void ForEachField(V& v) {
    v("first", first);
    v("last", last);
    v("step", step);
  }
  Status Validate() const {
    VO_VALIDATE(first >= 0, "first", first);
    VO_VALIDATE(last == -1 || last >= first, "last", last);
    VO_VALIDATE(step >= 1, "step", step);
    return OkStatus();
  }
};

/// Parses a KITTI calib.txt (P0 and P1 required, other lines ignored).
/// fx = P0[0], cx = P0[2], fy = P0[5], cy = P0[6], baseline = -P1[3] / P1[0].
/// Errors name the file and line ("calib.txt:2: P1 has 11 numbers, expected
/// 12"): malformed or non-finite numbers, P1 intrinsics differing from P0, a
/// non-negative P1[3] (right camera not to the right), a baseline above 5 m
/// (probably millimetres). width/height of the result are 0 (they come from
/// the images).
StatusOr<StereoCamera> ReadKittiCalib(const std::string& path);

/// Writes P0/P1 lines for a rectified camera (%.12e), readable by ReadKittiCalib.
Status WriteKittiCalib(const std::string& path, const StereoCamera& camera);

class KittiSequence {
 public:
  /// Opens a sequence folder. Checks the calibration, that both images of
  /// every selected frame exist, the first image's size (becomes
  /// camera().width/height), poses.txt and times.txt line counts.
  static StatusOr<KittiSequence> Open(const std::string& dir,
                                      const KittiOptions& options = {});
  /// Opens a KITTI-layout folder whose images are RAW through CAHV-family
  /// models (issue 15): calib.txt is not read; camera() is the rectifier's
  /// rectified pinhole pair, Read() rectifies each pair (the raw images must
  /// have the models' Dimensions), and poses.txt (T_cam0_cami in the raw left
  /// camera frame, see CahvStereoRectifier::R_rectleft_rawleft) is rotated
  /// into the rectified left frame.
  static StatusOr<KittiSequence> Open(const std::string& dir, const KittiOptions& options,
                                      std::shared_ptr<const CahvStereoRectifier> rectifier);
  /// Reads the two .cahv/.cahvor/.cahvore files (any kind, by contents),
  /// builds their CahvStereoRectifier and opens `dir` with it (vo_run --cahv).
  static StatusOr<KittiSequence> OpenWithCahvModels(const std::string& dir,
                                                    const KittiOptions& options,
                                                    const std::string& left_model_path,
                                                    const std::string& right_model_path);

  /// Number of selected frames.
  int size() const { return static_cast<int>(frame_numbers_.size()); }
  /// Reads selected frame i (0 <= i < size()): StereoFrame::index = i,
  /// timestamp from times.txt (else frame_number * 0.1 s). Every image is
  /// checked: missing, unreadable, truncated, 16-bit, size different from the
  /// first image or left/right size mismatch → error naming the file.
  /// Colour images are converted to gray.
  StatusOr<StereoFrame> Read(int i) const;

  const StereoCamera& camera() const { return camera_; }
  bool has_ground_truth() const { return !ground_truth_.empty(); }
  /// T_world_cam of each selected frame, re-based so that world = camera of
  /// the first selected frame (ground_truth()[0] = identity), as types.h asks.
  const std::vector<Eigen::Isometry3d>& ground_truth() const { return ground_truth_; }
  /// Timestamp (s) of each selected frame.
  const std::vector<double>& timestamps() const { return timestamps_; }
  /// File number (NNNNNN) of selected frame i.
  int frame_number(int i) const { return frame_numbers_.at(i); }
  const std::string& dir() const { return dir_; }
  /// Path of the left (camera 0) / right (camera 1) image of selected frame i.
  std::string LeftPath(int i) const;
  std::string RightPath(int i) const;

 private:
  static StatusOr<KittiSequence> OpenImpl(const std::string& dir, const KittiOptions& options,
                                          std::shared_ptr<const CahvStereoRectifier> rectifier);

  std::string dir_;
  StereoCamera camera_;
  std::shared_ptr<const CahvStereoRectifier> rectifier_;  // null: images already rectified
  std::vector<int> frame_numbers_;
  std::vector<double> timestamps_;
  std::vector<Eigen::Isometry3d> ground_truth_;
};

}  // namespace vo
