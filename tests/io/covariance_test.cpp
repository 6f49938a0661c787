// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/io/covariance.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace vo {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(CovarianceFile, RoundTripIsExactToNineDigits) {
  Matrix6d A;
  for (int k = 0; k < 36; ++k) A(k / 6, k % 6) = 1e-7 * (k + 1) * (k % 2 ? -1 : 1);
  Matrix6d N = Matrix6d::Constant(std::nan(""));
  const std::string path = Write("cov_ok.txt", "# comment\n" + FormatCovarianceLine(0, Matrix6d::Zero()) +
                                                   FormatCovarianceLine(1, A) + "\n" +
                                                   FormatCovarianceLine(7, N));
  auto f = ReadCovarianceFile(path);
  ASSERT_TRUE(f.ok()) << f.status().message();
  ASSERT_EQ(f->index.size(), 3u);
  EXPECT_EQ(f->index[2], 7);
  EXPECT_LE((f->covariance[1] - A).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_TRUE(std::isnan(f->covariance[2](3, 4)));
}

TEST(CovarianceFile, ErrorsNameFileAndLine) {
  const std::string good = FormatCovarianceLine(0, Matrix6d::Identity());
  struct Case {
    std::string text, expect;
  } cases[] = {
      {"0 1 2 3\n", ":1: expected the frame index and 36 values, found 4 fields"},
      {good + "x" + good.substr(1), ":2: frame index 'x'"},
      {good + good, ":2: frame index 0 does not increase"},
      {"1" + good.substr(1, good.size() - 3) + "z\n", ":1: value 36 '"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string path = Write("cov_bad" + std::to_string(i++) + ".txt", c.text);
    auto f = ReadCovarianceFile(path);
    ASSERT_FALSE(f.ok()) << c.expect;
    EXPECT_NE(f.status().message().find(path + c.expect), std::string::npos)
        << f.status().message();
  }
  EXPECT_FALSE(ReadCovarianceFile(::testing::TempDir() + "/no_such_cov.txt").ok());
}

}  // namespace
}  // namespace vo
