// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// vo_simulate: renders a synthetic stereo scenario into the KITTI odometry
// layout (image_0/, image_1/, calib.txt, poses.txt, times.txt).
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "vo/sim/simulate.h"
#include "vo/sim/world.h"

namespace {

void Usage(std::FILE* f) {
  std::string names;
  for (const auto& n : vo::sim::ScenarioNames()) names += (names.empty() ? "" : "|") + n;
  std::fprintf(f,
               "usage: vo_simulate --scenario NAME --out DIR [options]\n"
               "  --scenario NAME   %s\n"
               "  --out DIR         output folder (created; KITTI odometry layout)\n"
               "  --frames N        number of frames (default: the scenario's)\n"
               "  --seed S          scene, noise and drop seed (default 1)\n"
               "  --noise PX        Gaussian pixel noise sigma, grey levels (default 0)\n"
               "  --blur PX         Gaussian blur sigma in pixels (default 0)\n"
               "  --gain G          brightness gain (default 1)\n"
               "  --gain-jitter J   per-frame gain change: each frame's gain is G times a\n"
               "                    uniform draw in [1-J, 1+J] (seeded, the same for both\n"
               "                    cameras of a pair), J in [0, 1) (default 0)\n"
               "  --drop P          frame drop probability in [0, 1) (default 0)\n"
               "  --supersample K   1 or 2 (default 1)\n"
               "  --quiet           no progress output\n"
               "  --help            this text\n",
               names.c_str());
}

bool ParseDouble(const char* s, double* v) {
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(s, &end);
  return end != s && *end == '\0' && errno == 0;
}
bool ParseLong(const char* s, long long* v) {
  char* end = nullptr;
  errno = 0;
  *v = std::strtoll(s, &end, 10);
  return end != s && *end == '\0' && errno == 0;
}

int Fail(const std::string& msg) {
  std::fprintf(stderr, "vo_simulate: %s\n", msg.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario, out;
  long long frames = -1, seed = 1, supersample = 1;
  double noise = 0, blur = 0, gain = 1, gain_jitter = 0, drop = 0;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char** v) {
      if (i + 1 >= argc) return false;
      *v = argv[++i];
      return true;
    };
    const char* v = nullptr;
    if (a == "--help" || a == "-h") {
      Usage(stdout);
      return 0;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--scenario") {
      if (!value(&v)) return Fail("--scenario needs a value");
      scenario = v;
    } else if (a == "--out") {
      if (!value(&v)) return Fail("--out needs a value");
      out = v;
    } else if (a == "--frames") {
      if (!value(&v) || !ParseLong(v, &frames) || frames < 2) return Fail("--frames needs an integer >= 2");
    } else if (a == "--seed") {
      if (!value(&v) || !ParseLong(v, &seed) || seed < 0) return Fail("--seed needs a non-negative integer");
    } else if (a == "--noise") {
      if (!value(&v) || !ParseDouble(v, &noise) || noise < 0) return Fail("--noise needs a number >= 0");
    } else if (a == "--blur") {
      if (!value(&v) || !ParseDouble(v, &blur) || blur < 0) return Fail("--blur needs a number >= 0");
    } else if (a == "--gain") {
      if (!value(&v) || !ParseDouble(v, &gain) || gain <= 0) return Fail("--gain needs a number > 0");
    } else if (a == "--gain-jitter") {
      if (!value(&v) || !ParseDouble(v, &gain_jitter) || gain_jitter < 0 || gain_jitter >= 1)
        return Fail("--gain-jitter needs a number in [0, 1)");
    } else if (a == "--drop") {
      if (!value(&v) || !ParseDouble(v, &drop)) return Fail("--drop needs a number in [0, 1)");
    } else if (a == "--supersample") {
      if (!value(&v) || !ParseLong(v, &supersample)) return Fail("--supersample needs 1 or 2");
    } else {
      return Fail("unknown argument '" + a + "' (see --help)");
    }
  }
  if (scenario.empty()) return Fail("--scenario is required (see --help)");
  if (out.empty()) return Fail("--out is required (see --help)");
  auto sc = vo::sim::MakeScenario(scenario, static_cast<int>(frames),
                                  static_cast<std::uint64_t>(seed));
  if (!sc.ok()) return Fail(sc.status().message());
  vo::sim::SimulateOptions o;
  o.seed = static_cast<std::uint64_t>(seed);
  o.drop_probability = drop;
  o.render.noise_sigma = noise;
  o.render.blur_sigma = blur;
  o.render.gain = gain;
  o.render.gain_jitter = gain_jitter;
  o.render.supersample = static_cast<int>(supersample);
  auto n = vo::sim::WriteKittiScenario(*sc, out, o, [&](int done, int total) {
    if (!quiet && (done % 10 == 0 || done == total)) {
      std::fprintf(stderr, "\rvo_simulate: %d/%d frames", done, total);
      if (done == total) std::fprintf(stderr, "\n");
    }
  });
  if (!n.ok()) return Fail(n.status().message());
  std::printf("wrote %d frames of '%s' to %s\n", *n, scenario.c_str(), out.c_str());
  return 0;
}
