// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// vo_run: run a pipeline preset on a stereo sequence and write the trajectory.
//
//   vo_run --config FILE (--kitti DIR | --euroc DIR | --simulate NAME) --out DIR
//          [--first N] [--last M] [--step S] [--frames N] [--seed S] [--noise SIGMA]
//          [--blur PX] [--gain-jitter J] [--stop-on-bad-frame] [--cahv LEFT RIGHT] [--quiet]
//          [--threads N]
//          [--prior FILE|scenario [--prior-frame FILE] [--prior-sigma-t F] [--prior-sigma-r DEG]]
//
// The run itself is vo::RunSequence (include/vo/app/run.h); this file parses
// the command line and prints.
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "vo/app/run.h"

namespace {

const char* kUsage =
    "usage: vo_run --config FILE (--kitti DIR | --euroc DIR | --simulate NAME) --out DIR\n"
    "              [--first N] [--last M] [--step S] [--frames N] [--seed S] [--noise SIGMA]\n"
    "              [--blur PX] [--gain-jitter J] [--supersample K] [--quiet]\n"
    "              [--lengths L1,L2,...] [--imu-prior [--gyro-bias-from-first S]]\n"
    "              [--stop-on-bad-frame] [--cahv LEFT RIGHT] [--threads N]\n"
    "              [--prior FILE|scenario [--prior-frame FILE] [--prior-sigma-t F]\n"
    "               [--prior-sigma-floor M] [--prior-sigma-r DEG]]\n"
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
    "                    town, highway, rover, rover_slip, handheld (issue 12)\n"
    "  --out DIR         output folder (created): trajectory_kitti.txt (per frame, as it\n"
    "                    goes), trajectory_refined_kitti.txt (final poses after the\n"
    "                    refiner, written at the end), trajectory_tum.txt,\n"
    "                    stats.csv, config.yaml, covariance.txt, covariance_world.txt;\n"
    "                    with ground truth also eval.json,\n"
    "                    ground_truth_kitti.txt, trajectory.png, errors.png\n"
    "  --first N --last M  frame range (KITTI, EuRoC, simulate)\n"
    "  --step S          use every S-th frame\n"
    "  --frames N        number of synthetic frames (simulate; default per scenario)\n"
    "  --seed S          synthetic world seed, and the seed of the nuisances (default 1)\n"
    "  --noise SIGMA     Gaussian pixel noise, grey levels (default 0)\n"
    "  --blur PX         Gaussian blur sigma, pixels (default 0)\n"
    "  --gain-jitter J   per-frame gain change: each frame's gain is drawn\n"
    "                    uniformly in [1-J, 1+J] (seeded, the same for both cameras),\n"
    "                    J in [0, 1) (default 0)\n"
    "                    (the three nuisances: rendered into a synthetic world; with\n"
    "                    --kitti or --euroc applied to the real images as they are read:\n"
    "                    gain, blur, noise, rounded to 8 bits)\n"
    "  --supersample K   simulate: 1 ray per pixel (default) or 2 (2x2 rays averaged,\n"
    "                    a sensor's pixel-area integration: less aliasing)\n"
    "  --lengths L1,L2   evaluation segment lengths in metres (default: KITTI 100..800 m,\n"
    "                    or the lengths that fit a short sequence)\n"
    "  --imu-prior       EuRoC: give the pipeline the gyro-integrated rotation prior\n"
    "                    (off by default: the raw gyro is biased)\n"
    "  --gyro-bias-from-first S  with --imu-prior: remove the mean gyro rate of the\n"
    "                    first S seconds (the platform must be still then)\n"
    "  --prior FILE      the platform's dead-reckoned pose (wheel odometry + IMU) for every\n"
    "                    frame of the data set (KITTI pose format, frame 0 first, in the\n"
    "                    platform's start frame); its change between frames is each\n"
    "                    frame's motion prior: it places the search windows and boxes and\n"
    "                    is the fallback of a failed frame, never a measurement in the fit.\n"
    "                    With --simulate rover_slip, 'scenario' takes the scenario's own.\n"
    "                    Writes prior_kitti.txt; stats.csv's prior_m and slip columns\n"
    "  --prior-frame FILE  T_platform_camera, one KITTI pose line (default identity)\n"
    "  --prior-sigma-t F   the prior's translation 1-sigma as a fraction of its distance\n"
    "                    per frame (default 0.3)\n"
    "  --prior-sigma-floor M  ... plus this many metres (default 0.01)\n"
    "  --prior-sigma-r DEG    the prior's rotation 1-sigma per frame (default 0.2)\n"
    "  --stop-on-bad-frame  end the run at the first unusable frame (unreadable,\n"
    "                    empty, truncated or 16-bit image); by default such a frame\n"
    "                    is reported failed in stats.csv, its pose repeats the last\n"
    "                    one, and the next good frame's motion spans the gap\n"
    "  --quiet           no progress line\n"
    "  --threads N       run independent work of a frame at once on N threads (1-64;\n"
    "                    default: the config's pipeline: threads:, else 1); the\n"
    "                    output is byte for byte the same for any N\n"
    "Exit status: 0 success (unusable frames are warnings); 2 bad arguments or input;\n"
    "3 the run stopped early: on a bad frame with --stop-on-bad-frame, a write error,\n"
    "no usable frame, or SIGINT/SIGTERM (every pose computed before it is kept in the\n"
    "output files, trajectory_refined_kitti.txt included).\n";

// SIGINT/SIGTERM end the run after the current frame, with every output file
// written (trajectory_refined_kitti.txt included); a second signal kills.
volatile std::sig_atomic_t g_stop = 0;
extern "C" void OnStopSignal(int sig) {
  g_stop = 1;
  std::signal(sig, SIG_DFL);
}

int Fail(const std::string& reason, int code = 2) {
  std::fprintf(stderr, "vo_run: %s\n", reason.c_str());
  return code;
}

// A number in [lo, hi] (lo_open: (lo, hi]; hi_open: [lo, hi)).
bool ParseDouble(const std::string& s, double lo, double hi, double* v, bool lo_open = false,
                 bool hi_open = false) {
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !(lo_open ? x > lo : x >= lo) || !(hi_open ? x < hi : x <= hi)) {
    return false;
  }
  *v = x;
  return true;
}

bool ParseInt(const std::string& s, long lo, long hi, int* v) {
  char* end = nullptr;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || x < lo || x > hi) return false;
  *v = static_cast<int>(x);
  return true;
}

// The library's options plus what only the program does (the progress line).
struct Args : vo::RunOptions {
  bool quiet = false;
};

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
    } else if (k == "--stop-on-bad-frame") {
      a.stop_on_bad_frame = true;
    } else if (k == "--cahv") {
      if (i + 2 >= argc) return Fail("--cahv needs two model files, LEFT RIGHT (see --help)");
      a.cahv_left = argv[++i];
      a.cahv_right = argv[++i];
    } else if (k == "--config" || k == "--kitti" || k == "--euroc" || k == "--simulate" ||
               k == "--out" || k == "--first" || k == "--last" || k == "--step" ||
               k == "--frames" || k == "--seed" || k == "--lengths" || k == "--threads" || k == "--supersample" ||
               k == "--gyro-bias-from-first" || k == "--noise" || k == "--blur" ||
               k == "--gain-jitter" || k == "--prior" || k == "--prior-frame" ||
               k == "--prior-sigma-t" || k == "--prior-sigma-floor" || k == "--prior-sigma-r") {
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
      if (k == "--threads") ok = ParseInt(v, 1, 64, &a.threads);
      if (k == "--supersample") ok = ParseInt(v, 1, 2, &a.supersample);
      if (k == "--gyro-bias-from-first") ok = ParseDouble(v, 0, 3600, &a.gyro_bias_seconds, true, true);
      if (k == "--noise") ok = ParseDouble(v, 0, 100, &a.noise);
      if (k == "--blur") ok = ParseDouble(v, 0, 50, &a.blur);
      if (k == "--gain-jitter") ok = ParseDouble(v, 0, 1, &a.gain_jitter, false, true);
      if (k == "--prior") a.prior = v;
      if (k == "--prior-frame") a.prior_frame = v;
      if (k == "--prior-sigma-t") ok = ParseDouble(v, 0, 10, &a.prior_sigma.translation_sigma_fraction);
      if (k == "--prior-sigma-floor") {
        ok = ParseDouble(v, 0, 100, &a.prior_sigma.translation_sigma_floor_m, true);
      }
      if (k == "--prior-sigma-r") ok = ParseDouble(v, 0, 180, &a.prior_sigma.rotation_sigma_deg, true);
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
  if (a.last >= 0 && a.last < a.first) return Fail("--last is before --first");
  if (!a.cahv_left.empty() && a.kitti.empty()) return Fail("--cahv needs --kitti DIR");

  const bool progress = !a.quiet && isatty(fileno(stderr));
  vo::RunCallbacks callbacks;
  callbacks.warning = [](const std::string& w) {
    std::fprintf(stderr, "vo_run: warning: %s\n", w.c_str());
  };
  if (progress) {
    callbacks.progress = [](const vo::RunProgress& p) {
      std::fprintf(stderr, "\rframe %d/%d  %.1f fps  inliers %d  failed %d   ", p.frame, p.frames,
                   p.frame / std::max(p.elapsed_s, 1e-9), p.inliers, p.failed);
    };
  }
  callbacks.stop_requested = [] { return g_stop != 0; };
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
  auto summary = vo::RunSequence(a, callbacks);
  if (progress) std::fprintf(stderr, "\n");
  if (!summary.ok()) return Fail(summary.status().message());
  std::printf("frames %d  failed %d  mean %.2f ms/frame  mean inliers %.1f", summary->frames,
              summary->failed, summary->mean_ms, summary->mean_inliers);
  if (summary->unusable > 0) std::printf("  unusable %d", summary->unusable);
  std::printf("\n");
  if (summary->evaluated) std::printf("%s\n", summary->eval_text.c_str());
  return summary->stopped ? Fail(summary->stop_reason, 3) : 0;
}
