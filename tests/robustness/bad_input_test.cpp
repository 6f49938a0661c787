// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Bad input cases of issue 8 not covered elsewhere (the others are listed in
// docs/robustness.md with their tests). Each prints "[msg] <case>: <message>"
// so the documentation quotes real messages.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robustness/fault_harness.h"
#include "vo/io/kitti.h"
#include "vo/sim/world.h"

namespace vo {
namespace robustness {
namespace {

namespace fs = std::filesystem;

void Msg(const std::string& what, const Status& s) {
  std::printf("[msg] %s: %s\n", what.c_str(), s.ToString().c_str());
}

// Expects an error whose message contains every one of `needles`.
void ExpectError(const std::string& what, const Status& s, const std::vector<std::string>& needles) {
  Msg(what, s);
  ASSERT_FALSE(s.ok()) << what;
  for (const auto& n : needles) {
    EXPECT_NE(s.message().find(n), std::string::npos) << what << ": '" << n << "' not in " << s.message();
  }
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vo_robustness_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  fs::path dir_;
};

// ---- configuration ------------------------------------------------------------

using BadConfig = TempDir;

Status FromYaml(const std::string& yaml) {
  VO_ASSIGN_OR_RETURN(ConfigNode root, ConfigNode::LoadString(yaml, "bad.yaml"));
  PipelineBuilder b;
  return b.FromConfig(root);
}

TEST_F(BadConfig, PluginPathMissingOrNotAPlugin) {
  ExpectError("plugin path missing", FromYaml("plugins: [ /nonexistent/libvo_x.so ]\n"),
              {"/nonexistent/libvo_x.so"});
  // A file that exists but is no shared library at all.
  const std::string text = Write("not_a_library.so", "this is not an ELF file\n");
  ExpectError("plugin not a shared library", FromYaml("plugins: [ " + text + " ]\n"), {text});
}

TEST_F(BadConfig, PresetWithATypoedStageNameAndKey) {
  auto jpl = ConfigNode::LoadFile(std::string(VO_SOURCE_DIR) + "/configs/jpl.yaml");
  ASSERT_TRUE(jpl.ok());
  ExpectError("missing config file", ConfigNode::LoadFile(dir_.string() + "/nope.yaml").status(),
              {"nope.yaml", "not found"});
  ExpectError("YAML syntax error",
              ConfigNode::LoadString("pipeline:\n  min_inliers: 8\ndetector: { name: [forstner }\n",
                                     "bad.yaml")
                  .status(),
              {"bad.yaml:3", "syntax error"});
  ExpectError("unknown top-level key", FromYaml("pipelin: { min_inliers: 8 }\n"), {"pipelin"});
  ExpectError("wrong type (pipeline option)", FromYaml("pipeline: { min_inliers: eight }\n"),
              {"min_inliers"});
  ExpectError("out-of-range (pipeline option)", FromYaml("pipeline: { min_inliers: 1 }\n"),
              {"min_inliers"});
  ExpectError("unknown stage name",
              FromYaml("detector: { name: forstnr }\nstereo_matcher: pyramid_correlation\n"),
              {"forstnr", "forstner"});
  ExpectError("unknown option key",
              FromYaml("detector: { name: forstner, options: { grid_rowz: 3 } }\n"),
              {"grid_rowz", "detector"});
  ExpectError("wrong option type",
              FromYaml("detector: { name: forstner, options: { grid_rows: many } }\n"),
              {"grid_rows"});
  ExpectError("out-of-range option",
              FromYaml("detector: { name: forstner, options: { grid_rows: 0 } }\n"),
              {"grid_rows"});
}

// Fuzzing finding (fuzz_config, 2026-12-13): an empty key in a flow map makes
// cv::FileStorage throw std::length_error; ConfigNode::LoadString now catches
// std::exception too.
TEST_F(BadConfig, EmptyFlowKeyIsAnErrorNotAThrow) {
  for (const char* yaml : {"{ : 8 }\n", "detector: { : 8 }\n"}) {
    StatusOr<ConfigNode> r = InvalidArgumentError("not run");
    EXPECT_NO_THROW(r = ConfigNode::LoadString(yaml, "bad.yaml")) << yaml;
    ExpectError("empty flow key", r.status(), {"bad.yaml"});
  }
}

// Fuzzing findings (fuzz_config): OpenCV 4.6's YAML parser loops forever on
// " -d\ny\n-" and on "...\n-"; ConfigNode::LoadString refuses both shapes
// (indented first line, document markers) before OpenCV sees them.
TEST_F(BadConfig, InputsThatHangOpenCvAreRefusedWithTheLine) {
  ExpectError("dash scalar", ConfigNode::LoadString(" -d\ny\n-", "bad.yaml").status(),
              {"bad.yaml:1", "column 0"});
  ExpectError("document end", ConfigNode::LoadString("...\n-", "bad.yaml").status(),
              {"bad.yaml:1", "document markers"});
  ExpectError("document end later", ConfigNode::LoadString("a: 1\n...\n-", "bad.yaml").status(),
              {"bad.yaml:2", "document markers"});
  ExpectError("top-level flow map", ConfigNode::LoadString("{\xa0:y}u  -\n ", "bad.yaml").status(),
              {"bad.yaml:1", "column 0"});
  ExpectError("top-level tag", ConfigNode::LoadString("!e -y\n@  -\n#", "bad.yaml").status(),
              {"bad.yaml:1", "column 0"});
  // A leading %YAML header and comments/blank lines stay accepted.
  EXPECT_TRUE(ConfigNode::LoadString("%YAML:1.0\n---\n# c\n\na: 1\n", "ok.yaml").ok());
}

// ---- calibration ----------------------------------------------------------------

using BadCalib = TempDir;

constexpr const char* kP0 = "P0: 50 0 32 0 0 50 24 0 0 0 1 0\n";

TEST_F(BadCalib, EachDefectNamesFileLineAndRule) {
  struct Case {
    const char* what;
    std::string text;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {"missing file", "", {"cannot open"}},
      {"empty file", "\n", {"no 'P0:' line"}},
      {"missing P1", kP0, {"no 'P1:' line"}},
      {"line without key", std::string(kP0) + "50 0 32 -6 0 50 24 0 0 0 1 0\n", {":2:", "expected 'KEY: numbers'"}},
      {"non-numeric", std::string(kP0) + "P1: 50 0 32 -6 0 fifty 24 0 0 0 1 0\n", {":2:", "fifty"}},
      {"inf", std::string(kP0) + "P1: 50 0 32 -inf 0 50 24 0 0 0 1 0\n", {":2:", "not finite"}},
      {"zero focal length", "P0: 0 0 32 0 0 0 24 0 0 0 1 0\nP1: 0 0 32 -6 0 0 24 0 0 0 1 0\n", {":1:", "must be positive"}},
      {"negative focal length", "P0: -50 0 32 0 0 50 24 0 0 0 1 0\nP1: -50 0 32 6 0 50 24 0 0 0 1 0\n", {":1:", "must be positive"}},
      {"zero baseline", std::string(kP0) + "P1: 50 0 32 0 0 50 24 0 0 0 1 0\n", {":2:", "wrong sign"}},
      {"negative baseline (P1 wrong sign)", std::string(kP0) + "P1: 50 0 32 6 0 50 24 0 0 0 1 0\n", {":2:", "wrong sign"}},
      {"baseline in millimetres", std::string(kP0) + "P1: 50 0 32 -6000 0 50 24 0 0 0 1 0\n", {":2:", "millimetres"}},
      {"P1 intrinsics differ", std::string(kP0) + "P1: 51 0 32 -6 0 50 24 0 0 0 1 0\n", {":2:", "differ from P0"}},
      {"P0[3] not zero", "P0: 50 0 32 5 0 50 24 0 0 0 1 0\nP1: 50 0 32 -6 0 50 24 0 0 0 1 0\n", {":1:", "reference"}},
  };
  for (const auto& c : cases) {
    const std::string path = c.text.empty() ? (dir_ / "absent.txt").string()
                                            : Write(std::string("calib_") + std::to_string(&c - &cases[0]) + ".txt", c.text);
    auto cam = ReadKittiCalib(path);
    ExpectError(std::string("calib ") + c.what, cam.status(), c.needles);
  }
}

// ---- images -----------------------------------------------------------------------

class BadImages : public TempDir {
 protected:
  void SetUp() override {
    TempDir::SetUp();
    Write("calib.txt", std::string(kP0) + "P1: 50 0 32 -6 0 50 24 0 0 0 1 0\n");
    fs::create_directories(dir_ / "image_0");
    fs::create_directories(dir_ / "image_1");
  }
  std::string Img(int cam, int i) {
    char b[32];
    std::snprintf(b, sizeof(b), "image_%d/%06d.png", cam, i);
    return (dir_ / b).string();
  }
  void WritePair(int i, cv::Size size) {
    cv::Mat m(size, CV_8UC1);
    cv::randu(m, 0, 255);
    cv::imwrite(Img(0, i), m);
    cv::imwrite(Img(1, i), m);
  }
};

TEST_F(BadImages, EmptyFileAndOneByOneImages) {
  WritePair(0, {64, 48});
  WritePair(1, {64, 48});
  std::ofstream(Img(1, 1), std::ios::trunc);  // 0-byte right image
  auto seq = KittiSequence::Open(dir_.string());
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  ExpectError("0-byte image", seq->Read(1).status(), {"000001.png", "empty file"});

  // A sequence of 1x1 images opens (size comes from the images) and every
  // preset refuses or survives it: an error or a reported failure, no crash.
  fs::remove_all(dir_ / "image_0");
  fs::remove_all(dir_ / "image_1");
  fs::create_directories(dir_ / "image_0");
  fs::create_directories(dir_ / "image_1");
  for (int i = 0; i < 3; ++i) WritePair(i, {1, 1});
  ExpectError("1x1 images, principal point outside", KittiSequence::Open(dir_.string()).status(),
              {"lies outside the image (width = 1)"});
  Write("calib.txt", "P0: 50 0 0 0 0 50 0 0 0 0 1 0\nP1: 50 0 0 -6 0 50 0 0 0 0 1 0\n");
  auto tiny = KittiSequence::Open(dir_.string());
  ASSERT_TRUE(tiny.ok()) << tiny.status().ToString();
  EXPECT_EQ(tiny->camera().width, 1);
  for (const auto& preset : Presets()) {
    auto p = BuildPreset(preset, tiny->camera());
    if (!p.ok()) {
      Msg("1x1 images, " + preset + " Build", p.status());
      continue;
    }
    for (int i = 0; i < tiny->size(); ++i) {
      auto f = tiny->Read(i);
      ASSERT_TRUE(f.ok()) << f.status().ToString();
      auto r = p->Process(*f);
      if (!r.ok()) {
        Msg("1x1 images, " + preset + " Process", r.status());
        continue;
      }
      if (i > 0) {
        EXPECT_FALSE(r->success) << preset;
        std::printf("[msg] 1x1 images, %s frame %d: success=false, reason: %s\n", preset.c_str(), i,
                    r->failure_reason.c_str());
        EXPECT_FALSE(r->failure_reason.empty());
      }
    }
  }
}

TEST_F(BadImages, PipelineRefusesUnusableImagesAndKeepsThePose) {
  const StereoCamera cam = sim::DefaultTestCamera();
  auto p = BuildPreset("jpl", cam);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  auto sc = sim::MakeScenario("forward", 20, 1);
  ASSERT_TRUE(sc.ok());
  StereoFrame good, next;
  ASSERT_TRUE(sim::RenderStereo(*sc->world, cam, sc->T_world_cam[0], {}, 1, &good).ok());
  ASSERT_TRUE(sim::RenderStereo(*sc->world, cam, sc->T_world_cam[1], {}, 2, &next).ok());
  ASSERT_TRUE(p->Process(good).ok());
  const Eigen::Isometry3d before = p->T_world_curr();
  auto with = [&](cv::Mat l, cv::Mat r) {
    StereoFrame f = good;
    f.index = 1;
    f.left = l;
    f.right = r;
    return p->Process(f).status();
  };
  ExpectError("empty left image (pipeline)", with(cv::Mat(), good.right), {"frame 1", "left image is empty"});
  ExpectError("1x1 images (pipeline)", with(cv::Mat(1, 1, CV_8UC1), cv::Mat(1, 1, CV_8UC1)),
              {"1x1", "does not match the calibration"});
  cv::Mat colour;
  cv::cvtColor(good.left, colour, cv::COLOR_GRAY2BGR);
  ExpectError("colour image (pipeline)", with(colour, good.right), {"not 8-bit single-channel"});
  cv::Mat deep;
  good.left.convertTo(deep, CV_16U, 256);
  ExpectError("16-bit image (pipeline)", with(good.left, deep), {"right image is not 8-bit"});
  ExpectError("left/right size mismatch (pipeline)", with(good.left, cv::Mat(10, 10, CV_8UC1)),
              {"differ in size"});
  EXPECT_TRUE(p->T_world_curr().isApprox(before));
  StereoFrame again = next;
  again.index = 1;
  auto r = p->Process(again);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->success) << r->failure_reason;
}

TEST_F(BadImages, MessagesOfTheReaderCases) {
  // Re-runs the KITTI reader cases of tests/io/kitti_test.cpp to quote their
  // messages; the assertions live there.
  for (int i = 0; i < 4; ++i) WritePair(i, {64, 48});
  {
    std::ofstream(Img(0, 1), std::ios::trunc) << "garbage, not an image";
    auto seq = KittiSequence::Open(dir_.string());
    ASSERT_TRUE(seq.ok());
    ExpectError("unreadable image", seq->Read(1).status(), {"000001.png"});
  }
  WritePair(1, {64, 48});
  fs::resize_file(Img(1, 2), fs::file_size(Img(1, 2)) / 2);
  {
    auto seq = KittiSequence::Open(dir_.string());
    ASSERT_TRUE(seq.ok());
    ExpectError("truncated PNG", seq->Read(2).status(), {"truncated"});
  }
  WritePair(2, {64, 48});
  cv::imwrite(Img(0, 3), cv::Mat(48, 64, CV_16UC1, cv::Scalar(1000)));
  {
    auto seq = KittiSequence::Open(dir_.string());
    ASSERT_TRUE(seq.ok());
    ExpectError("16-bit image", seq->Read(3).status(), {"16-bit"});
  }
  WritePair(3, {64, 48});
  cv::imwrite(Img(1, 3), cv::Mat(40, 64, CV_8UC1, cv::Scalar(9)));
  {
    auto seq = KittiSequence::Open(dir_.string());
    ExpectError("left/right size mismatch", seq.ok() ? seq->Read(3).status() : seq.status(), {"000003.png"});
  }
  WritePair(3, {80, 60});
  {
    auto seq = KittiSequence::Open(dir_.string());
    ExpectError("size changes mid-sequence", seq.ok() ? seq->Read(3).status() : seq.status(), {"000003.png"});
  }
  WritePair(3, {64, 48});
  fs::remove(Img(1, 2));
  ExpectError("missing image", KittiSequence::Open(dir_.string()).status(), {"image_1/000002.png"});
}

}  // namespace
}  // namespace robustness
}  // namespace vo
