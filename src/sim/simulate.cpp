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
namespace {

// Issue 15: prior.txt, the platform's dead-reckoned pose of each written
// frame in the platform frame of the first one (KITTI format), and
// prior_frame.txt, T_platform_camera on one line: what `vo_run --prior
// prior.txt --prior-frame prior_frame.txt` reads. Nothing without a prior.
Status WritePlatformPrior(const Scenario& sc, const std::vector<int>& kept, const fs::path& root) {
  if (sc.platform_prior.empty()) return OkStatus();
  if (sc.platform_prior.size() != sc.T_world_cam.size()) {
    return InvalidArgumentError("scenario '" + sc.name + "': platform prior has " +
                                std::to_string(sc.platform_prior.size()) + " poses for " +
                                std::to_string(sc.T_world_cam.size()) + " frames");
  }
  const Eigen::Isometry3d P0_inv = sc.platform_prior[static_cast<std::size_t>(kept[0])].inverse();
  std::vector<Eigen::Isometry3d> prior;
  for (int i : kept) prior.push_back(P0_inv * sc.platform_prior[static_cast<std::size_t>(i)]);
  VO_RETURN_IF_ERROR(WriteKittiPoses((root / "prior.txt").string(), prior));
  return WriteKittiPoses((root / "prior_frame.txt").string(), {sc.T_platform_cam});
}

}  // namespace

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
  VO_RETURN_IF_ERROR(WritePlatformPrior(sc, kept, root));
  return written;
}

}  // namespace sim
}  // namespace vo
