// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Issue 17's regression check without a clock: each preset's per-frame work on
// kitti-06-000-050 frames 0-19 (stage calls, items each stage kind takes in
// and gives out, motion hypotheses tracked) must not grow by more than 20 % against the
// checked-in reference tests/presets/work_reference.txt. Outputs are
// deterministic, so the counts are exact; a speed-up that lowers them should
// lower the reference too (the test prints the current values; with
// VO_WRITE_WORK_REFERENCE=1 it rewrites the file instead of checking).
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "support/presets.h"
#include "vo/io/kitti.h"
#include "vo/pipeline.h"

namespace vo {
namespace {

constexpr int kFrames = 20;
constexpr double kAllowedGrowth = 1.2;

std::string ReferencePath() {
  return std::string(VO_SOURCE_DIR) + "/tests/presets/work_reference.txt";
}

std::string KittiDir() {
  const char* env = std::getenv("VO_DATA_DIR");
  return (env ? std::string(env) : std::string(VO_SOURCE_DIR) + "/../shared/data") +
         "/kitti-06-000-050";
}

// "<preset>.<metric>" -> per-frame mean over frames 1..kFrames-1.
using Work = std::map<std::string, double>;

Work Measure(const std::string& preset, const KittiSequence& seq) {
  Work w;
  StatusOr<Pipeline> pipe = testing::BuildPreset(preset, seq.camera());
  EXPECT_TRUE(pipe.ok()) << pipe.status().message();
  if (!pipe.ok()) return w;
  for (int i = 0; i < kFrames && i < seq.size(); ++i) {
    StatusOr<StereoFrame> f = seq.Read(i);
    EXPECT_TRUE(f.ok()) << f.status().message();
    if (!f.ok()) return w;
    StatusOr<MotionResult> r = pipe->Process(*f);
    EXPECT_TRUE(r.ok()) << r.status().message();
    if (!r.ok() || i == 0) continue;  // the first frame only bootstraps
    const std::string p = preset + ".";
    w[p + "hypotheses"] += r->hypotheses_tried;
    for (const StageSummary& s : r->stages) {
      w[p + s.stage + ".calls"] += 1;
      w[p + s.stage + ".items_in"] += s.input_count;
      w[p + s.stage + ".items_out"] += s.output_count;
    }
  }
  for (auto& kv : w) kv.second /= (kFrames - 1);
  return w;
}

Work ReadReference(const std::string& path) {
  Work w;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key;
    double v = 0.0;
    if (ss >> key >> v) w[key] = v;
  }
  return w;
}

TEST(WorkBudget, NoPresetDoesMoreThan20PercentMoreWorkPerFrame) {
  StatusOr<KittiSequence> seq = KittiSequence::Open(KittiDir());
  if (!seq.ok()) GTEST_SKIP() << "KITTI sequence not found: " << seq.status().message();
  Work now;
  for (const char* preset : {"best", "jpl", "johansson"}) {
    const Work w = Measure(preset, *seq);
    now.insert(w.begin(), w.end());
  }
  std::ostringstream text;
  text << "# Per-frame work of each preset on kitti-06-000-050 frames 1-" << kFrames - 1
       << " (tests/presets/work_budget_test.cpp): stage calls, items in, hypotheses.\n";
  for (const auto& kv : now) text << kv.first << " " << kv.second << "\n";
  const char* write = std::getenv("VO_WRITE_WORK_REFERENCE");
  if (write != nullptr && std::string(write) == "1") {
    std::ofstream(ReferencePath()) << text.str();
    GTEST_SKIP() << "wrote " << ReferencePath();
  }
  const Work ref = ReadReference(ReferencePath());
  ASSERT_FALSE(ref.empty()) << "no reference in " << ReferencePath()
                            << " (VO_WRITE_WORK_REFERENCE=1 writes it)";
  std::cout << text.str();
  for (const auto& kv : ref) {
    const auto it = now.find(kv.first);
    ASSERT_NE(it, now.end()) << kv.first << " is in the reference but no longer measured";
    EXPECT_LE(it->second, kAllowedGrowth * kv.second + 1e-9)
        << kv.first << ": " << it->second << " per frame, reference " << kv.second;
  }
  for (const auto& kv : now) {
    EXPECT_NE(ref.count(kv.first), 0u) << kv.first << " is new: add it to " << ReferencePath();
  }
}

}  // namespace
}  // namespace vo
