// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// vo_run: run a pipeline preset on a stereo sequence and write the trajectory.
//
//   vo_run --config FILE (--kitti DIR | --euroc DIR | --simulate NAME) --out DIR
//          [--first N] [--last M] [--step S] [--frames N] [--seed S] [--noise SIGMA]
//          [--blur PX] [--gain-jitter J] [--cahv LEFT RIGHT] [--quiet]
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "vo/eval/metrics.h"
#include "vo/io/euroc.h"
#include "vo/io/kitti.h"
#include "vo/io/trajectory.h"
#include "vo/pipeline.h"
#include "vo/sim/world.h"

namespace {

const char* kUsage =
    "usage: vo_run --config FILE (--kitti DIR | --euroc DIR | --simulate NAME) --out DIR\n"
    "              [--first N] [--last M] [--step S] [--frames N] [--seed S] [--noise SIGMA]\n"
    "              [--blur PX] [--gain-jitter J] [--quiet]\n"
    "              [--lengths L1,L2,...] [--imu-prior [--gyro-bias-from-first S]]\n"
    "              [--cahv LEFT RIGHT]\n"
    "\n"
    "Runs the visual odometry pipeline described by FILE (see configs/) on a sequence.\n"
    "  --config FILE     pipeline preset (YAML), e.g. configs/best.yaml\n"
    "  --kitti DIR       KITTI odometry layout (image_0/, image_1/, calib.txt[, poses.txt])\n"
    "  --cahv LEFT RIGHT with --kitti: the images are raw through these JPL camera models\n"
    "                    (.cahv, .cahvor or .cahvore, the kind by contents), which replace\n"
    "                    calib.txt; each pair is rectified before the pipeline (docs/cahv.md)\n"
    "  --euroc DIR       EuRoC/ASL layout (DIR/mav0/cam0 ...); raw images are rectified\n"
    "  --simulate NAME   synthetic world: still, rotate90, forward, sideways, free,\n"
    "                    johansson6, drive (the default when no data set is named: drive),\n"
    "                    town, highway, rover, handheld (issue 12)\n"
    "  --out DIR         output folder (created): trajectory_kitti.txt, trajectory_tum.txt,\n"
    "                    stats.csv, config.yaml; with ground truth also eval.json,\n"
    "                    ground_truth_kitti.txt, trajectory.png, errors.png\n"
    "  --first N --last M  frame range (KITTI, EuRoC, simulate)\n"
    "  --step S          use every S-th frame\n"
    "  --frames N        number of synthetic frames (simulate; default per scenario)\n"
    "  --seed S          synthetic world seed (default 1)\n"
    "  --noise SIGMA     synthetic Gaussian pixel noise, grey levels (default 0)\n"
    "  --blur PX         synthetic Gaussian blur sigma, pixels (default 0)\n"
    "  --gain-jitter J   synthetic per-frame gain change: each frame's gain is drawn\n"
    "                    uniformly in [1-J, 1+J] (seeded, the same for both cameras),\n"
    "                    J in [0, 1) (default 0)\n"
    "  --lengths L1,L2   evaluation segment lengths in metres (default: KITTI 100..800 m,\n"
    "                    or the lengths that fit a short sequence)\n"
    "  --imu-prior       EuRoC: give the pipeline the gyro-integrated rotation prior\n"
    "                    (off by default: the raw gyro is biased)\n"
    "  --gyro-bias-from-first S  with --imu-prior: remove the mean gyro rate of the\n"
    "                    first S seconds (the platform must be still then)\n"
    "  --quiet           no progress line\n"
    "Exit status: 0 success; 2 bad arguments or input; 3 the run stopped on a bad frame\n"
    "(every pose computed before it is kept in the output files).\n";

int Fail(const std::string& reason, int code = 2) {
  std::fprintf(stderr, "vo_run: %s\n", reason.c_str());
  return code;
}

bool ParseInt(const std::string& s, long lo, long hi, int* v) {
  char* end = nullptr;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || x < lo || x > hi) return false;
  *v = static_cast<int>(x);
  return true;
}

bool MakeDirs(const std::string& path) {
  std::string p;
  for (std::size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!p.empty()) {
        struct stat st {};
        if (stat(p.c_str(), &st) != 0 && mkdir(p.c_str(), 0755) != 0) return false;
      }
    }
    if (i < path.size()) p += path[i];
  }
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// A uniform view of the three kinds of input.
struct Source {
  int size = 0;
  vo::StereoCamera camera;
  std::vector<Eigen::Isometry3d> ground_truth;  // empty when unknown
  std::vector<double> timestamps;
  std::function<vo::StatusOr<vo::StereoFrame>(int)> read;
  std::vector<std::string> warnings;
};

struct Args {
  std::string config, kitti, euroc, simulate, out;
  std::string cahv_left, cahv_right;  ///< --cahv: raw-image camera models (KITTI layout)
  int first = 0, last = -1, step = 1, frames = -1, seed = 1;
  bool quiet = false;
  bool imu_prior = false;
  double gyro_bias_seconds = 0.0;
  double noise = 0.0;  ///< synthetic pixel noise sigma, grey levels
  double blur = 0.0;   ///< synthetic blur sigma, px
  double gain_jitter = 0.0;  ///< synthetic per-frame gain change, [0, 1)
  std::vector<double> lengths;
};

vo::Status OpenSource(const Args& a, Source* src) {
  if (!a.kitti.empty()) {
    vo::KittiOptions o;
    o.first = a.first;
    o.last = a.last;
    o.step = a.step;
    VO_RETURN_IF_ERROR(o.Validate());
    VO_ASSIGN_OR_RETURN(vo::KittiSequence seq,
                        a.cahv_left.empty() ? vo::KittiSequence::Open(a.kitti, o)
                                            : vo::KittiSequence::OpenWithCahvModels(
                                                  a.kitti, o, a.cahv_left, a.cahv_right));
    auto shared = std::make_shared<vo::KittiSequence>(std::move(seq));
    src->size = shared->size();
    src->camera = shared->camera();
    src->ground_truth = shared->ground_truth();
    src->timestamps = shared->timestamps();
    src->read = [shared](int i) { return shared->Read(i); };
    return vo::OkStatus();
  }
  if (!a.euroc.empty()) {
    VO_ASSIGN_OR_RETURN(vo::EurocSequence seq, vo::EurocSequence::Open(a.euroc));
    if (a.imu_prior && a.gyro_bias_seconds > 0 && seq.size() > 0) {
      // The platform is assumed still for the first S seconds: their mean gyro
      // rate is the bias (EuRoC sequences start on the ground).
      const std::int64_t t0 = seq.timestamp_ns(0);
      const std::int64_t t1 = t0 + static_cast<std::int64_t>(a.gyro_bias_seconds * 1e9);
      VO_ASSIGN_OR_RETURN(Eigen::Vector3d bias, seq.MeanGyro(t0, t1));
      vo::EurocOptions eo;
      eo.gyro_bias = {bias.x(), bias.y(), bias.z()};
      VO_ASSIGN_OR_RETURN(seq, vo::EurocSequence::Open(a.euroc, eo));
      src->warnings.push_back("gyro bias from the first " + std::to_string(a.gyro_bias_seconds) +
                              " s: " + std::to_string(bias.x()) + " " + std::to_string(bias.y()) +
                              " " + std::to_string(bias.z()) + " rad/s");
    }
    auto shared = std::make_shared<vo::EurocSequence>(std::move(seq));
    const bool use_imu = a.imu_prior;
    const int last = a.last < 0 ? shared->size() - 1 : std::min(a.last, shared->size() - 1);
    std::vector<int> idx;
    for (int i = a.first; i <= last; i += a.step) idx.push_back(i);
    src->size = static_cast<int>(idx.size());
    src->camera = shared->camera();
    src->warnings = shared->warnings();
    if (shared->has_ground_truth() &&
        static_cast<int>(shared->ground_truth().size()) == shared->size()) {
      const Eigen::Isometry3d T0_inv = shared->ground_truth()[static_cast<std::size_t>(idx.front())].inverse();
      for (int i : idx) src->ground_truth.push_back(T0_inv * shared->ground_truth()[static_cast<std::size_t>(i)]);
    }
    for (int i : idx) src->timestamps.push_back(1e-9 * static_cast<double>(shared->timestamp_ns(i) - shared->timestamp_ns(idx.front())));
    src->read = [shared, idx, use_imu](int i) -> vo::StatusOr<vo::StereoFrame> {
      VO_ASSIGN_OR_RETURN(vo::StereoFrame f, shared->Read(idx[static_cast<std::size_t>(i)]));
      f.index = i;
      f.prior = vo::MotionPrior();
      if (use_imu && i > 0) {
        // Gyro rotation prior between the two selected frames, when the IMU is there.
        auto prior = shared->GyroPrior(shared->timestamp_ns(idx[static_cast<std::size_t>(i - 1)]),
                                       shared->timestamp_ns(idx[static_cast<std::size_t>(i)]));
        if (prior.ok()) f.prior = *prior;
      }
      return f;
    };
    if (src->size <= 0) return vo::InvalidArgumentError("--first/--last select no EuRoC frame");
    return vo::OkStatus();
  }
  VO_ASSIGN_OR_RETURN(vo::sim::Scenario sc, vo::sim::MakeScenario(a.simulate, a.frames,
                                                                 static_cast<std::uint64_t>(a.seed)));
  auto shared = std::make_shared<vo::sim::Scenario>(std::move(sc));
  const int n = static_cast<int>(shared->T_world_cam.size());
  const int last = a.last < 0 ? n - 1 : std::min(a.last, n - 1);
  std::vector<int> idx;
  for (int i = a.first; i <= last; i += a.step) idx.push_back(i);
  if (idx.empty()) return vo::InvalidArgumentError("--first/--last select no synthetic frame");
  src->size = static_cast<int>(idx.size());
  src->camera = shared->camera;
  const Eigen::Isometry3d T0_inv = shared->T_world_cam[static_cast<std::size_t>(idx.front())].inverse();
  for (int i : idx) {
    src->ground_truth.push_back(T0_inv * shared->T_world_cam[static_cast<std::size_t>(i)]);
    src->timestamps.push_back(shared->frame_interval_s * (i - idx.front()));
  }
  const std::uint64_t seed = static_cast<std::uint64_t>(a.seed);
  vo::sim::RenderOptions ro;
  ro.noise_sigma = a.noise;
  ro.blur_sigma = a.blur;
  ro.gain_jitter = a.gain_jitter;
  src->read = [shared, idx, seed, ro](int i) -> vo::StatusOr<vo::StereoFrame> {
    vo::StereoFrame f;
    const int k = idx[static_cast<std::size_t>(i)];
    VO_RETURN_IF_ERROR(vo::sim::RenderStereo(*shared->world, shared->camera,
                                             shared->T_world_cam[static_cast<std::size_t>(k)], ro,
                                             seed * 1000003ull + static_cast<std::uint64_t>(k), &f));
    f.index = i;
    f.timestamp = shared->frame_interval_s * k;
    return f;
  };
  return vo::OkStatus();
}

// Consistency of the reported motion covariances (issue 5: "an honest
// uncertainty"): the NEES of each successful frame's T_prev_curr against the
// ground-truth motion, mean and median (6 and 5.35 for a calibrated Sigma),
// added to the JSON object and the summary text. Frames whose covariance is
// not positive definite are counted apart.
void AppendMotionNees(const std::vector<Eigen::Isometry3d>& gt, const std::vector<int>& frames,
                      const std::vector<Eigen::Isometry3d>& motion,
                      const std::vector<vo::Matrix6d>& sigma, std::string* json,
                      std::string* summary) {
  std::vector<Eigen::Isometry3d> est, truth;
  std::vector<vo::Matrix6d> cov;
  int skipped = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const std::size_t i = static_cast<std::size_t>(frames[k]);
    if (i >= gt.size()) continue;
    const vo::Matrix6d S = 0.5 * (sigma[k] + sigma[k].transpose());
    if (Eigen::LLT<vo::Matrix6d>(S).info() != Eigen::Success) {
      ++skipped;
      continue;
    }
    est.push_back(motion[k]);
    truth.push_back(gt[i - 1].inverse() * gt[i]);
    cov.push_back(S);
  }
  if (est.empty()) return;
  auto nees = vo::eval::AverageNees(est, truth, cov);
  if (!nees.ok()) return;
  std::vector<double> v = nees->per_frame;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  const double median = v[v.size() / 2];
  char buf[256];
  std::snprintf(buf, sizeof buf,
                ", \"motion_nees_frames\": %d, \"motion_nees_mean\": %.6g, "
                "\"motion_nees_median\": %.6g, \"motion_nees_lower95\": %.6g, "
                "\"motion_nees_upper95\": %.6g, \"motion_nees_skipped\": %d}",
                nees->frames, nees->mean_nees, median, nees->lower95, nees->upper95, skipped);
  if (!json->empty() && json->back() == '}') {
    json->pop_back();
    *json += buf;
  }
  std::snprintf(buf, sizeof buf,
                "\nmotion NEES       mean %.3f, median %.3f over %d frames (calibrated: mean in "
                "[%.3f, %.3f], median 5.35)",
                nees->mean_nees, median, nees->frames, nees->lower95, nees->upper95);
  *summary += buf;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&](std::string* v) {
      if (i + 1 >= argc) return false;
      *v = argv[++i];
      return true;
    };
    std::string v;
    if (k == "--help" || k == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (k == "--quiet") {
      a.quiet = true;
    } else if (k == "--imu-prior") {
      a.imu_prior = true;
    } else if (k == "--cahv") {
      if (i + 2 >= argc) return Fail("--cahv needs two model files, LEFT RIGHT (see --help)");
      a.cahv_left = argv[++i];
      a.cahv_right = argv[++i];
    } else if (k == "--config" || k == "--kitti" || k == "--euroc" || k == "--simulate" ||
               k == "--out" || k == "--first" || k == "--last" || k == "--step" ||
               k == "--frames" || k == "--seed" || k == "--lengths" ||
               k == "--gyro-bias-from-first" || k == "--noise" || k == "--blur" ||
               k == "--gain-jitter") {
      if (!value(&v)) return Fail(k + " needs a value (see --help)");
      bool ok = true;
      if (k == "--config") a.config = v;
      if (k == "--kitti") a.kitti = v;
      if (k == "--euroc") a.euroc = v;
      if (k == "--simulate") a.simulate = v;
      if (k == "--out") a.out = v;
      if (k == "--first") ok = ParseInt(v, 0, 100000000, &a.first);
      if (k == "--last") ok = ParseInt(v, -1, 100000000, &a.last);
      if (k == "--step") ok = ParseInt(v, 1, 100000, &a.step);
      if (k == "--frames") ok = ParseInt(v, 2, 1000000, &a.frames);
      if (k == "--seed") ok = ParseInt(v, 0, 2000000000, &a.seed);
      if (k == "--gyro-bias-from-first") {
        char* end = nullptr;
        a.gyro_bias_seconds = std::strtod(v.c_str(), &end);
        ok = !v.empty() && *end == '\0' && a.gyro_bias_seconds > 0 && a.gyro_bias_seconds < 3600;
      }
      if (k == "--noise") {
        char* end = nullptr;
        a.noise = std::strtod(v.c_str(), &end);
        ok = !v.empty() && *end == '\0' && a.noise >= 0 && a.noise <= 100;
      }
      if (k == "--blur") {
        char* end = nullptr;
        a.blur = std::strtod(v.c_str(), &end);
        ok = !v.empty() && *end == '\0' && a.blur >= 0 && a.blur <= 50;
      }
      if (k == "--gain-jitter") {
        char* end = nullptr;
        a.gain_jitter = std::strtod(v.c_str(), &end);
        ok = !v.empty() && *end == '\0' && a.gain_jitter >= 0 && a.gain_jitter < 1;
      }
      if (k == "--lengths") {
        a.lengths.clear();
        std::size_t pos = 0;
        while (ok && pos <= v.size()) {
          const std::size_t comma = v.find(',', pos);
          const std::string item = v.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
          char* end = nullptr;
          const double l = std::strtod(item.c_str(), &end);
          ok = !item.empty() && *end == '\0' && l > 0;
          a.lengths.push_back(l);
          if (comma == std::string::npos) break;
          pos = comma + 1;
        }
      }
      if (!ok) return Fail("bad value '" + v + "' for " + k);
    } else {
      return Fail("unknown argument '" + k + "' (see --help)");
    }
  }
  if (a.config.empty()) return Fail("--config FILE is required (see --help)");
  if (a.out.empty()) return Fail("--out DIR is required (see --help)");
  const int sources = !a.kitti.empty() + !a.euroc.empty() + !a.simulate.empty();
  if (sources > 1) return Fail("give only one of --kitti, --euroc, --simulate");
  if (sources == 0) a.simulate = "drive";
  if (!a.cahv_left.empty() && a.kitti.empty()) return Fail("--cahv needs --kitti DIR");
  if (a.last >= 0 && a.last < a.first) return Fail("--last is before --first");

  auto root = vo::ConfigNode::LoadFile(a.config);
  if (!root.ok()) return Fail(root.status().message());
  Source src;
  vo::Status st = OpenSource(a, &src);
  if (!st.ok()) return Fail(st.message());
  for (const std::string& w : src.warnings) std::fprintf(stderr, "vo_run: warning: %s\n", w.c_str());
  if (src.size < 1) return Fail("the sequence has no frames");

  vo::PipelineBuilder builder;
  st = builder.FromConfig(*root);
  if (!st.ok()) return Fail(st.message());
  builder.SetCamera(src.camera);
  auto pipeline = builder.Build();
  if (!pipeline.ok()) return Fail(a.config + ": " + pipeline.status().message());

  if (!MakeDirs(a.out)) return Fail("cannot create output folder '" + a.out + "'");
  {
    std::ofstream cfg(a.out + "/config.yaml");
    cfg << pipeline->EffectiveConfigYaml();
    if (!cfg) return Fail("cannot write " + a.out + "/config.yaml");
  }
  auto kitti_out = vo::TrajectoryWriter::Open(a.out + "/trajectory_kitti.txt", vo::TrajectoryFormat::kKitti);
  auto tum_out = vo::TrajectoryWriter::Open(a.out + "/trajectory_tum.txt", vo::TrajectoryFormat::kTum);
  auto stats_out = vo::FrameStatsWriter::Open(
      a.out + "/stats.csv",
      {"tracker", "detector", "stereo_matcher", "outlier_rejector", "motion_solver"});
  if (!kitti_out.ok()) return Fail(kitti_out.status().message());
  if (!tum_out.ok()) return Fail(tum_out.status().message());
  if (!stats_out.ok()) return Fail(stats_out.status().message());

  const bool progress = !a.quiet && isatty(fileno(stderr));
  std::vector<Eigen::Isometry3d> estimate;
  // Per frame: the motion and its covariance when the frame succeeded with a
  // valid covariance (for the NEES against ground truth).
  std::vector<int> cov_frames;
  std::vector<Eigen::Isometry3d> cov_motion;
  std::vector<vo::Matrix6d> cov_sigma;
  int failed = 0;
  double total_ms = 0.0;
  long inliers = 0;
  int exit_code = 0;
  const auto t_start = std::chrono::steady_clock::now();
  for (int i = 0; i < src.size; ++i) {
    auto frame = src.read(i);
    if (!frame.ok()) {
      exit_code = Fail("frame " + std::to_string(i) + ": " + frame.status().message(), 3);
      break;
    }
    auto r = pipeline->Process(*frame);
    if (!r.ok()) {
      exit_code = Fail("frame " + std::to_string(i) + ": " + r.status().message(), 3);
      break;
    }
    estimate.push_back(r->T_world_curr);
    const double t = i < static_cast<int>(src.timestamps.size()) ? src.timestamps[static_cast<std::size_t>(i)] : frame->timestamp;
    vo::Status w = (*kitti_out)->Append(t, r->T_world_curr);
    if (w.ok()) w = (*tum_out)->Append(t, r->T_world_curr);
    if (w.ok()) w = (*stats_out)->Append(*r);
    if (!w.ok()) {
      exit_code = Fail(w.message(), 3);
      break;
    }
    if (!r->success) ++failed;
    if (i > 0 && r->success && r->covariance_valid) {
      cov_frames.push_back(i);
      cov_motion.push_back(r->T_prev_curr);
      cov_sigma.push_back(r->covariance);
    }
    if (i > 0) {
      total_ms += r->total_ms;
      inliers += r->num_inliers;
    }
    if (progress) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      std::fprintf(stderr, "\rframe %d/%d  %.1f fps  inliers %d  failed %d   ", i + 1, src.size,
                   (i + 1) / std::max(s, 1e-9), r->num_inliers, failed);
    }
  }
  if (progress) std::fprintf(stderr, "\n");
  (void)(*kitti_out)->Close();
  (void)(*tum_out)->Close();
  (void)(*stats_out)->Close();
  const int n = static_cast<int>(estimate.size());
  std::printf("frames %d  failed %d  mean %.2f ms/frame  mean inliers %.1f\n", n, failed,
              n > 1 ? total_ms / (n - 1) : 0.0, n > 1 ? static_cast<double>(inliers) / (n - 1) : 0.0);
  if (!src.ground_truth.empty() && n >= 2) {
    std::vector<Eigen::Isometry3d> gt(src.ground_truth.begin(), src.ground_truth.begin() + n);
    vo::Status wg = vo::WriteKittiPoses(a.out + "/ground_truth_kitti.txt", gt);
    if (!wg.ok()) std::fprintf(stderr, "vo_run: warning: %s\n", wg.message().c_str());
    vo::eval::EvalOptions eo;
    eo.segment_lengths_m = a.lengths;
    auto e = vo::eval::Evaluate(gt, estimate, eo);
    if (e.ok()) {
      std::string json_text = vo::eval::EvaluationToJson(*e);
      std::string summary = vo::eval::EvaluationSummary(*e);
      AppendMotionNees(gt, cov_frames, cov_motion, cov_sigma, &json_text, &summary);
      std::ofstream json(a.out + "/eval.json");
      json << json_text << "\n";
      std::printf("%s\n", summary.c_str());
      vo::Status p1 = vo::eval::PlotTopView(a.out + "/trajectory.png", gt, estimate);
      vo::Status p2 = vo::eval::PlotErrorOverDistance(a.out + "/errors.png", *e, gt);
      if (!p1.ok()) std::fprintf(stderr, "vo_run: warning: %s\n", p1.message().c_str());
      if (!p2.ok()) std::fprintf(stderr, "vo_run: warning: %s\n", p2.message().c_str());
    } else {
      std::fprintf(stderr, "vo_run: warning: evaluation skipped: %s\n", e.status().message().c_str());
    }
  }
  return exit_code;
}
