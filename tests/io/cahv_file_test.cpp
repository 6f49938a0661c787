// vo-test-libs: vo_io vo_camera vo_core vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The .cahv/.cahvor/.cahvore reader: the layouts cmod, mrcal and Vision
// Workbench write, the kind from the keys, and an error with a line number for
// every malformed input.
#include "vo/io/cahv_file.h"

#include <cstdio>
#include <filesystem>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <unistd.h>

namespace vo {
namespace {

// A cmod/mrcal-style CAHVOR with comments, ignored keys and an S block.
const char* kCahvor =
    "# MER navcam\n"
    "Model = CAHVOR = perspective, distortion\n"
    "Dimensions = 1024 1024\n"
    "C =     0.5 1.25 -0.75\n"
    "A =  0 0 1\n"
    "H =  1236.0 0 511.3\n"
    "V =  0 1231.0 508.9\n"
    "O =  0 0 1\n"
    "R =  0.0005 -0.12 0.03\n"
    "\n"
    "S =\n"
    "  1 0 0 0\n"
    "  0 1 0 0\n"
    "\n"
    "Hs = 1236.0\n"
    "Theta = -1.5707963267948966 (-90.0 deg)\n"
    "S internal =\n"
    "  1 2 3 4 5\n";

StatusOr<CahvFamilyModel> Parse(const std::string& text) { return ParseCahvModel(text, "t.cahv"); }

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(CahvFile, ReadsCmodStyleCahvorIgnoringOtherKeysAndBlocks) {
  auto m = Parse(kCahvor);
  ASSERT_TRUE(m.ok()) << m.status().message();
  ASSERT_EQ(m->kind(), CahvKind::kCahvor);
  const CahvorModel& c = std::get<CahvorModel>(m->model);
  EXPECT_EQ(c.cahv.width, 1024);
  EXPECT_EQ(c.cahv.C, Eigen::Vector3d(0.5, 1.25, -0.75));
  EXPECT_EQ(c.cahv.H, Eigen::Vector3d(1236.0, 0, 511.3));
  EXPECT_EQ(c.R, Eigen::Vector3d(0.0005, -0.12, 0.03));
}

TEST(CahvFile, KindFromTheKeysPresent) {
  const std::string cahv = "C = 0 0 0\nA = 0 0 1\nH = 500 0 320\nV = 0 500 240\n";
  auto a = Parse(cahv);
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->kind(), CahvKind::kCahv);
  EXPECT_EQ(a->cahv().width, 0) << "Dimensions are optional (Vision Workbench omits them)";
  const std::string ore = cahv + "O = 0 0 1\nR = 0 0.01 0\nE = 0.001 0 0\n";
  // Vision Workbench: T = 1 perspective, 2 fisheye, 3 general with P.
  struct Case {
    std::string tail;
    double linearity;
  } cases[] = {{"T = 1\nP = 1\n", 1.0},
               {"T = 2\n", 0.0},
               {"T = 3\nP = 0.34\n", 0.34},
               // mrcal: Model = CAHVORE3,L = general.
               {"Model = CAHVORE3,0.25 = general\n", 0.25},
               {"Model = CAHVORE2 = fisheye\n", 0.0}};
  for (const Case& k : cases) {
    auto e = Parse(ore + k.tail);
    ASSERT_TRUE(e.ok()) << k.tail << e.status().message();
    ASSERT_EQ(e->kind(), CahvKind::kCahvore);
    EXPECT_EQ(std::get<CahvoreModel>(e->model).linearity, k.linearity) << k.tail;
  }
}

TEST(CahvFile, EveryErrorNamesTheLine) {
  const std::string base = kCahvor;
  struct Case {
    std::string text;
    std::string where;  // "t.cahv:<line>"
    std::string what;
  } cases[] = {
      {Replace(base, "A =  0 0 1\n", ""), "t.cahv:17", "'A = x y z'"},
      {Replace(base, "A =  0 0 1\n", "A = 0 1\n"), "t.cahv:5", "A has 2 numbers, expected 3"},
      {Replace(base, "A =  0 0 1\n", "A = 0 0 x1\n"), "t.cahv:5", "'x1'"},
      {Replace(base, "A =  0 0 1\n", "A = 0 0 nan\n"), "t.cahv:5", "not finite"},
      {Replace(base, "A =  0 0 1\n", "A = 0 0 2\n"), "t.cahv:5", "unit vector"},
      {Replace(base, "V =  0 1231.0 508.9\n", "V = 0 -1231.0 508.9\n"), "t.cahv", "right, down"},
      {Replace(base, "O =  0 0 1\n", "O = 0 0 1\nC = 1 2 3\n"), "t.cahv:9", "C given twice (first on line 4)"},
      {Replace(base, "R =  0.0005 -0.12 0.03\n", ""), "t.cahv:8", "O without R"},
      {Replace(base, "O =  0 0 1\n", ""), "t.cahv:8", "R (CAHVOR) needs O"},
      {Replace(base, "Dimensions = 1024 1024\n", "Dimensions = 1024.5 1024\n"), "t.cahv:3", "whole numbers"},
      {Replace(base, "# MER navcam\n", "just words\n"), "t.cahv:1", "expected 'Key = values'"},
      {Replace(base, "Hs = 1236.0\n", "1 2 3\n"), "t.cahv:15", "expected 'Key = values'"},
      {Replace(base, "Hs = 1236.0\n", "= 3\n"), "t.cahv:15", "not a key"},
      {Replace(base, "Hs = 1236.0\n", "C =\n"), "t.cahv:15", "C given twice"},
      {Replace(base, "H =  1236.0 0 511.3\n", "H =\n"), "t.cahv:6", "H has no value"},
      {base + "E = 0 0 0\n", "t.cahv:19", "without a linearity"},
      {base + "E = 0 0 0\nT = 3\n", "t.cahv:20", "T = 3 (general) needs P"},
      {base + "E = 0 0 0\nT = 1\nP = 0.5\n", "t.cahv:21", "contradicts T = 1"},
      {base + "E = 0 0 0\nT = 4\n", "t.cahv:20", "not a CAHVORE type"},
      {base + "E = 0 0 0\nT = 3\nP = 1.5\n", "t.cahv:20", "linearity"},
      {base + "E = 0 0 0\nModel = CAHVORE3 = general\n", "t.cahv:20", "Model given twice"},
      {base + "T = 1\n", "t.cahv:19", "without E"},
      {"", "t.cahv:0", "'C = x y z'"},
      {std::string("C = 0 0 0\n\0\n", 12), "t.cahv:2", "NUL"},
  };
  for (const Case& k : cases) {
    auto m = Parse(k.text);
    ASSERT_FALSE(m.ok()) << k.what;
    const std::string& msg = m.status().message();
    EXPECT_EQ(msg.rfind(k.where + ":", 0), 0u) << k.what << " -> " << msg;
    EXPECT_NE(msg.find(k.what), std::string::npos) << msg;
  }
}

TEST(CahvFile, WriteReadRoundTripIsExact) {
  CahvoreModel e;
  e.cahv.C = Eigen::Vector3d(0.1, 1.0 / 3.0, -2.5e-3);
  e.cahv.A = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  e.cahv.H = 380.123456789 * Eigen::Vector3d(1, 0, -0.1).normalized() + 512.25 * e.cahv.A;
  e.cahv.V = e.cahv.A.cross(e.cahv.H).normalized() * 379.5 + 510.0 * e.cahv.A;
  e.cahv.width = 1024;
  e.cahv.height = 768;
  e.O = e.cahv.A;
  e.R = Eigen::Vector3d(1e-3, 2e-2, -4e-3);
  e.E = Eigen::Vector3d(2e-3, 1e-2, -3e-3);
  e.linearity = 0.34;
  const std::string path =
      (std::filesystem::temp_directory_path() / ("vo_cahv_rt_" + std::to_string(::getpid()) + ".cahvore")).string();
  for (CahvFamilyModel m : {CahvFamilyModel{e}, CahvFamilyModel{CahvorModel{e.cahv, e.O, e.R}},
                            CahvFamilyModel{e.cahv}}) {
    ASSERT_TRUE(WriteCahvModelFile(path, m).ok());
    auto back = ReadCahvModelFile(path);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_EQ(back->kind(), m.kind());
    EXPECT_EQ(back->cahv().C, m.cahv().C);
    EXPECT_EQ(back->cahv().H, m.cahv().H);
    EXPECT_EQ(back->cahv().V, m.cahv().V);
    EXPECT_EQ(back->cahv().height, 768);
    if (m.kind() == CahvKind::kCahvore) {
      EXPECT_EQ(std::get<CahvoreModel>(back->model).E, e.E);
      EXPECT_EQ(std::get<CahvoreModel>(back->model).linearity, 0.34);
    }
  }
  std::remove(path.c_str());
  auto missing = ReadCahvModelFile("/nonexistent/x.cahvor");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace vo
