// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/sim/simulate.h"

#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "vo/io/kitti.h"
#include "vo/io/trajectory.h"

namespace vo {
namespace sim {
namespace fs = std::filesystem;

StatusOr<int> WriteKittiScenario(const Scenario& sc, const std::string& out_dir,
                                 const SimulateOptions& options,
                                 const std::function<void(int, int)>& progress) {
  VO_RETURN_IF_ERROR(options.Validate().WithContext("SimulateOptions"));
  if (!sc.world) return InvalidArgumentError("scenario '" + sc.name + "' has no world");
  if (sc.T_world_cam.empty()) return InvalidArgumentError("scenario '" + sc.name + "' has no poses");
  std::error_code ec;
  const fs::path root(out_dir);
  for (const char* sub : {"image_0", "image_1"}) {
    fs::create_directories(root / sub, ec);
    if (ec) return NotFoundError((root / sub).string() + ": cannot create: " + ec.message());
  }
  VO_RETURN_IF_ERROR(WriteKittiCalib((root / "calib.txt").string(), sc.camera));
  const std::vector<int> kept =
      KeptFrames(static_cast<int>(sc.T_world_cam.size()), options.drop_probability, options.seed);
  VO_ASSIGN_OR_RETURN(auto poses,
                      TrajectoryWriter::Open((root / "poses.txt").string(), TrajectoryFormat::kKitti));
  std::FILE* times = std::fopen((root / "times.txt").string().c_str(), "w");
  if (!times) return NotFoundError((root / "times.txt").string() + ": cannot open for writing");
  const Eigen::Isometry3d T_first_world = sc.T_world_cam[kept[0]].inverse();
  int written = 0;
  Status status;
  for (int i : kept) {
    StereoFrame f;
    status = RenderStereo(*sc.world, sc.camera, sc.T_world_cam[i], options.render,
                          options.seed * 1000003ULL + static_cast<std::uint64_t>(i), &f);
    if (!status.ok()) break;
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", written);
    try {
      if (!cv::imwrite((root / "image_0" / name).string(), f.left) ||
          !cv::imwrite((root / "image_1" / name).string(), f.right)) {
        status = DataLossError((root / "image_0" / name).string() + ": cannot write PNG");
        break;
      }
    } catch (const cv::Exception& e) {
      status = DataLossError((root / "image_0" / name).string() + ": " + e.what());
      break;
    }
    status = poses->Append(0, T_first_world * sc.T_world_cam[i]);
    if (!status.ok()) break;
    std::fprintf(times, "%.6e\n", i * sc.frame_interval_s);
    std::fflush(times);
    ++written;
    if (progress) progress(written, static_cast<int>(kept.size()));
  }
  std::fclose(times);
  VO_RETURN_IF_ERROR(status);
  VO_RETURN_IF_ERROR(poses->Close());
  return written;
}

}  // namespace sim
}  // namespace vo
