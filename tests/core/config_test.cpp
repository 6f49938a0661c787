// vo-test-libs: vo_core
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/config.h"

#include <gtest/gtest.h>

namespace vo {
namespace {

struct DemoOptions {
  int cells = 10;
  double sigma = 1.5;
  bool flag = false;
  std::string mode = "a";
  std::vector<int> levels = {2, 0};
  template <class V>
  void ForEachField(V& v) {
    v("cells", cells);
    v("sigma", sigma);
    v("flag", flag);
    v("mode", mode);
    v("levels", levels);
  }
  Status Validate() const {
    VO_VALIDATE(cells >= 1, "cells", cells);
    VO_VALIDATE(mode == "a" || mode == "b", "mode", mode);
    return OkStatus();
  }
};

TEST(Config, ReadsFieldsAndKeepsDefaults) {
  auto root = ConfigNode::LoadString("opts: { cells: 4, flag: true, levels: [3, 1, 0] }\n", "t.yaml");
  ASSERT_TRUE(root.ok()) << root.status().ToString();
  DemoOptions o;
  ASSERT_TRUE(ReadOptions((*root)["opts"], &o).ok());
  EXPECT_EQ(o.cells, 4);
  EXPECT_DOUBLE_EQ(o.sigma, 1.5);
  EXPECT_TRUE(o.flag);
  EXPECT_EQ(o.levels, (std::vector<int>{3, 1, 0}));
}

TEST(Config, UnknownKeyNamesFileKeyAndKnownKeys) {
  auto root = ConfigNode::LoadString("opts: { celss: 4 }\n", "t.yaml");
  ASSERT_TRUE(root.ok());
  DemoOptions o;
  Status s = ReadOptions((*root)["opts"], &o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("t.yaml: opts.celss"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("unknown key"), std::string::npos);
  EXPECT_NE(s.message().find("cells"), std::string::npos);
}

TEST(Config, WrongTypeNamesFileAndKey) {
  auto root = ConfigNode::LoadString("opts: { cells: \"many\" }\n", "t.yaml");
  ASSERT_TRUE(root.ok());
  DemoOptions o;
  Status s = ReadOptions((*root)["opts"], &o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("t.yaml: opts.cells"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("expected an integer"), std::string::npos) << s.message();
}

TEST(Config, OutOfRangeNamesFileKeyAndRule) {
  auto root = ConfigNode::LoadString("opts: { cells: 0 }\n", "t.yaml");
  ASSERT_TRUE(root.ok());
  DemoOptions o;
  Status s = ReadOptions((*root)["opts"], &o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("t.yaml: opts"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("cells = 0. Violated constraint: cells >= 1"), std::string::npos)
      << s.message();
}

TEST(Config, SyntaxErrorAndMissingFileAreErrors) {
  EXPECT_FALSE(ConfigNode::LoadString("opts: { cells: [1, 2\n", "bad.yaml").ok());
  auto bad = ConfigNode::LoadString("a: 1\nb:\n  - { name: x, mode: 3d }\n", "bad.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.yaml:3: YAML syntax error"), std::string::npos)
      << bad.status().message();
  auto missing = ConfigNode::LoadFile("/nonexistent/vo.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/vo.yaml"), std::string::npos);
}

TEST(Config, WriteThenReadRoundTrips) {
  DemoOptions o;
  o.cells = 7;
  o.mode = "b";
  o.flag = true;
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "opts" << "{";
  WriteOptions(o, &fs);
  fs << "}";
  std::string text = fs.releaseAndGetString();
  auto root = ConfigNode::LoadString(text, "dump.yaml");
  ASSERT_TRUE(root.ok()) << text;
  DemoOptions back;
  ASSERT_TRUE(ReadOptions((*root)["opts"], &back).ok()) << text;
  EXPECT_EQ(back.cells, 7);
  EXPECT_EQ(back.mode, "b");
  EXPECT_TRUE(back.flag);
  EXPECT_EQ(back.levels, o.levels);
}

}  // namespace
}  // namespace vo
