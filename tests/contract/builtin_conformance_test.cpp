// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Runs the shipped conformance suites (include/vo/testing/conformance.h) over
// every built-in stage, and checks the registry lists exactly the stages vo ships.
#include "vo/testing/conformance.h"

#include <gtest/gtest.h>

namespace vo {
namespace testing {
namespace {

TEST(BuiltinRegistry, ListsEveryShippedStage) {
  EXPECT_EQ(Registry<Detector>::Names(), (std::vector<std::string>{"fast_grid", "forstner"}));
  EXPECT_EQ(Registry<StereoMatcher>::Names(),
            (std::vector<std::string>{"brief_stereo", "pyramid_correlation"}));
  EXPECT_EQ(Registry<Tracker>::Names(),
            (std::vector<std::string>{"brief_temporal", "predicted_correlation"}));
  EXPECT_EQ(Registry<OutlierRejector>::Names(),
            (std::vector<std::string>{"ransac_f", "residual_rigidity", "rigidity"}));
  EXPECT_EQ(Registry<MotionSolver>::Names(),
            (std::vector<std::string>{"lm_cloud", "ml", "schonemann"}));
  EXPECT_EQ(Registry<Refiner>::Names(), (std::vector<std::string>{"none", "window_ba"}));
}

TEST(BuiltinRegistry, UnknownNameListsTheBuiltins) {
  auto s = Registry<MotionSolver>::Create("icp", ConfigNode());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("known: lm_cloud, ml, schonemann"), std::string::npos)
      << s.status().message();
}

INSTANTIATE_TEST_SUITE_P(Builtin, DetectorConformance, ::testing::Values("forstner", "fast_grid"),
                         ParamName);
INSTANTIATE_TEST_SUITE_P(Builtin, StereoMatcherConformance,
                         ::testing::Values("pyramid_correlation", "brief_stereo"), ParamName);
INSTANTIATE_TEST_SUITE_P(Builtin, TrackerConformance,
                         ::testing::Values("predicted_correlation", "brief_temporal"), ParamName);
INSTANTIATE_TEST_SUITE_P(Builtin, OutlierRejectorConformance,
                         ::testing::Values("rigidity", "residual_rigidity", "ransac_f"), ParamName);
INSTANTIATE_TEST_SUITE_P(Builtin, MotionSolverConformance,
                         ::testing::Values("schonemann", "ml", "lm_cloud"), ParamName);
INSTANTIATE_TEST_SUITE_P(Builtin, RefinerConformance, ::testing::Values("none", "window_ba"),
                         ParamName);

}  // namespace
}  // namespace testing
}  // namespace vo
