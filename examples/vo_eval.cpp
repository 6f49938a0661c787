// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// vo_eval: trajectory accuracy (KITTI t_err/r_err, ATE, RPE, Johansson eq. 4.1)
// of an estimate against ground truth, as text or JSON, with optional plots.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include "vo/eval/consistency.h"
#include "vo/eval/metrics.h"
#include "vo/io/trajectory.h"

namespace {

void Usage(std::FILE* f) {
  std::fprintf(f,
               "usage: vo_eval --gt FILE --est FILE [options]\n"
               "  --gt FILE          ground-truth trajectory (T_world_cam per frame)\n"
               "  --est FILE         estimated trajectory\n"
               "  --format F         kitti (default; same frames line by line) or tum\n"
               "                     (t tx ty tz qx qy qz qw, associated by timestamp)\n"
               "  --max-dt S         TUM association tolerance in seconds (default 0.01)\n"
               "  --lengths L1,L2..  KITTI segment lengths in metres (default: automatic,\n"
               "                     100..800 m, or the lengths that fit a short sequence)\n"
               "  --start-step N     frames between segment starts (default 1)\n"
               "  --normalize M      actual (default; GT segment path) or nominal (L, devkit)\n"
               "  --rebase           re-base both trajectories to their first pose\n"
               "  --json             print one JSON object instead of the summary\n"
               "  --plot DIR         write DIR/trajectory_top.png and DIR/t_err_over_distance.png\n"
               "                     (and DIR/errors_sigma.png with a motion covariance)\n"
               "  --cov FILE         covariances of T_prev_curr (vo_run's covariance.txt;\n"
               "                     default: covariance.txt beside --est, when present)\n"
               "  --cov-world FILE   covariances of T_world_cam (default: covariance_world.txt\n"
               "                     beside --est, when present)\n"
               "  --stats FILE       vo_run's stats.csv: only its success frames are checked\n"
               "                     against the covariances (default: beside --est, when present)\n"
               "  --help             this text\n");
}

int Fail(const std::string& msg) {
  std::fprintf(stderr, "vo_eval: %s\n", msg.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string gt_path, est_path, format = "kitti", plot_dir, cov_path, world_path, stats_path;
  bool json = false;
  double max_dt = 0.01;
  vo::eval::EvalOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string* v) {
      if (i + 1 >= argc) return false;
      *v = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      Usage(stdout);
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--rebase") {
      options.rebase = true;
    } else if (a == "--gt") {
      if (!value(&gt_path)) return Fail("--gt needs a file");
    } else if (a == "--est") {
      if (!value(&est_path)) return Fail("--est needs a file");
    } else if (a == "--format") {
      if (!value(&format)) return Fail("--format needs kitti or tum");
    } else if (a == "--cov") {
      if (!value(&cov_path)) return Fail("--cov needs a file");
    } else if (a == "--cov-world") {
      if (!value(&world_path)) return Fail("--cov-world needs a file");
    } else if (a == "--stats") {
      if (!value(&stats_path)) return Fail("--stats needs a file");
    } else if (a == "--plot") {
      if (!value(&plot_dir)) return Fail("--plot needs a folder");
    } else if (a == "--normalize") {
      if (!value(&options.normalize)) return Fail("--normalize needs actual or nominal");
    } else if (a == "--max-dt") {
      char* end = nullptr;
      if (!value(&v) || (max_dt = std::strtod(v.c_str(), &end), *end != '\0') || !(max_dt > 0))
        return Fail("--max-dt needs a positive number of seconds");
    } else if (a == "--start-step") {
      char* end = nullptr;
      long s = 0;
      if (!value(&v) || (s = std::strtol(v.c_str(), &end, 10), *end != '\0') || s < 1)
        return Fail("--start-step needs an integer >= 1");
      options.start_step = static_cast<int>(s);
    } else if (a == "--lengths") {
      if (!value(&v)) return Fail("--lengths needs a comma-separated list of metres");
      std::stringstream ss(v);
      std::string item;
      while (std::getline(ss, item, ',')) {
        char* end = nullptr;
        const double l = std::strtod(item.c_str(), &end);
        if (item.empty() || *end != '\0' || !(l > 0)) {
          return Fail("--lengths: '" + item + "' is not a positive number of metres");
        }
        options.segment_lengths_m.push_back(l);
      }
    } else {
      return Fail("unknown argument '" + a + "' (see --help)");
    }
  }
  if (gt_path.empty() || est_path.empty()) return Fail("--gt and --est are required (see --help)");
  auto fmt = vo::ParseTrajectoryFormat(format);
  if (!fmt.ok()) return Fail(fmt.status().message());
  auto gt = vo::ReadTrajectory(gt_path, *fmt);
  if (!gt.ok()) return Fail(gt.status().message());
  auto est = vo::ReadTrajectory(est_path, *fmt);
  if (!est.ok()) return Fail(est.status().message());
  std::vector<Eigen::Isometry3d> g = gt->poses, e = est->poses;
  if (*fmt == vo::TrajectoryFormat::kTum) {
    vo::Status s = vo::eval::AssociateByTime(gt->timestamps, gt->poses, est->timestamps,
                                             est->poses, max_dt, &g, &e);
    if (!s.ok()) return Fail(s.message());
  } else if (g.size() != e.size()) {
    return Fail(gt_path + " has " + std::to_string(g.size()) + " poses but " + est_path + " has " +
                std::to_string(e.size()) + " (KITTI files must list the same frames)");
  }
  auto ev = vo::eval::Evaluate(g, e, options);
  if (!ev.ok()) return Fail(ev.status().message());
  if (!plot_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(plot_dir, ec);
    if (ec) return Fail(plot_dir + ": cannot create: " + ec.message());
    vo::Status s = vo::eval::PlotTopView(plot_dir + "/trajectory_top.png", g, e);
    if (!s.ok()) return Fail(s.message());
    if (ev->num_segments > 0) {
      s = vo::eval::PlotErrorOverDistance(plot_dir + "/t_err_over_distance.png", *ev, g);
      if (!s.ok()) return Fail(s.message());
    }
  }
  vo::eval::CovarianceReport cov;
  if (*fmt == vo::TrajectoryFormat::kKitti) {
    const vo::eval::CovarianceFiles files =
        vo::eval::FindCovarianceFiles(est_path, {cov_path, world_path, stats_path});
    auto r = vo::eval::CheckCovarianceFiles(g, e, files, plot_dir);
    if (!r.ok()) return Fail(r.status().message());
    cov = *r;
  } else if (!cov_path.empty() || !world_path.empty()) {
    return Fail("--cov and --cov-world need --format kitti (one line per frame)");
  }
  if (json) {
    std::printf("%s\n",
                vo::eval::AddJsonMembers(vo::eval::EvaluationToJson(*ev), cov.json_members).c_str());
  } else {
    std::printf("%s%s", vo::eval::EvaluationSummary(*ev).c_str(), cov.text.c_str());
  }
  return 0;
}
