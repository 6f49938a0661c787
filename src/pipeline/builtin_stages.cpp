// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Explicit registration of every stage shipped with vo (no static
// self-registration: STYLE.md practice 3). Each factory reads the stage's
// options struct from its config node (strict: unknown keys, wrong types and
// out-of-range values are errors) and calls the typed Make…() function.
#include "vo/registry.h"

#include "vo/detector.h"
#include "vo/motion_solver.h"
#include "vo/outlier_rejector.h"
#include "vo/stereo_matcher.h"
#include "vo/tracker.h"

#if __has_include("vo/detector/forstner.h")
#include "vo/detector/forstner.h"
#define VO_HAS_FORSTNER 1
#endif
#if __has_include("vo/detector/fast_grid.h")
#include "vo/detector/fast_grid.h"
#define VO_HAS_FAST_GRID 1
#endif
#if __has_include("vo/stereo_matcher/pyramid_correlation.h")
#include "vo/stereo_matcher/pyramid_correlation.h"
#define VO_HAS_PYRAMID_CORRELATION 1
#endif
#if __has_include("vo/stereo_matcher/brief_stereo.h")
#include "vo/stereo_matcher/brief_stereo.h"
#define VO_HAS_BRIEF_STEREO 1
#endif
#if __has_include("vo/tracker/predicted_correlation.h")
#include "vo/tracker/predicted_correlation.h"
#define VO_HAS_PREDICTED_CORRELATION 1
#endif
#if __has_include("vo/tracker/brief_temporal.h")
#include "vo/tracker/brief_temporal.h"
#define VO_HAS_BRIEF_TEMPORAL 1
#endif
#if __has_include("vo/outlier_rejector/ransac_f.h")
#include "vo/outlier_rejector/ransac_f.h"
#define VO_HAS_RANSAC_F 1
#endif
#if __has_include("vo/outlier_rejector/rigidity.h")
#include "vo/outlier_rejector/rigidity.h"
#define VO_HAS_RIGIDITY 1
#endif
#if __has_include("vo/outlier_rejector/residual_rigidity.h")
#include "vo/outlier_rejector/residual_rigidity.h"
#define VO_HAS_RESIDUAL_RIGIDITY 1
#endif
#include "vo/motion_solver/lm_cloud.h"
#include "vo/motion_solver/ml.h"
#include "vo/motion_solver/schonemann.h"

namespace vo {
namespace internal {
namespace {

template <typename StageT, typename Options, typename MakeFn>
void Add(const char* name, MakeFn make) {
  // Built-in names are unique by construction; a failure here is a vo bug.
  Status s = Registry<StageT>::Register(name, OptionsFactory<StageT, Options>(make));
  VO_CHECK(s.ok());
}

}  // namespace

void RegisterBuiltinStages() {
#ifdef VO_HAS_FORSTNER
  Add<Detector, ForstnerOptions>("forstner", [](const ForstnerOptions& o) { return MakeForstnerDetector(o); });
#endif
#ifdef VO_HAS_FAST_GRID
  Add<Detector, FastGridOptions>("fast_grid", [](const FastGridOptions& o) { return MakeFastGridDetector(o); });
#endif
#ifdef VO_HAS_PYRAMID_CORRELATION
  Add<StereoMatcher, PyramidCorrelationOptions>(
      "pyramid_correlation",
      [](const PyramidCorrelationOptions& o) { return MakePyramidCorrelationMatcher(o); });
#endif
#ifdef VO_HAS_BRIEF_STEREO
  Add<StereoMatcher, BriefStereoOptions>(
      "brief_stereo", [](const BriefStereoOptions& o) { return MakeBriefStereoMatcher(o); });
#endif
#ifdef VO_HAS_PREDICTED_CORRELATION
  Add<Tracker, PredictedCorrelationOptions>(
      "predicted_correlation",
      [](const PredictedCorrelationOptions& o) { return MakePredictedCorrelationTracker(o); });
#endif
#ifdef VO_HAS_BRIEF_TEMPORAL
  Add<Tracker, BriefTemporalOptions>(
      "brief_temporal", [](const BriefTemporalOptions& o) { return MakeBriefTemporalTracker(o); });
#endif
#ifdef VO_HAS_RANSAC_F
  Add<OutlierRejector, RansacFOptions>("ransac_f",
                                       [](const RansacFOptions& o) { return MakeRansacFRejector(o); });
#endif
#ifdef VO_HAS_RIGIDITY
  Add<OutlierRejector, RigidityOptions>("rigidity",
                                        [](const RigidityOptions& o) { return MakeRigidityRejector(o); });
#endif
#ifdef VO_HAS_RESIDUAL_RIGIDITY
  Add<OutlierRejector, ResidualRigidityOptions>(
      "residual_rigidity",
      [](const ResidualRigidityOptions& o) { return MakeResidualRigidityRejector(o); });
#endif
  Add<MotionSolver, SchonemannOptions>("schonemann",
                                       [](const SchonemannOptions& o) { return MakeSchonemannSolver(o); });
  Add<MotionSolver, MlOptions>("ml", [](const MlOptions& o) { return MakeMlSolver(o); });
  Add<MotionSolver, LmCloudOptions>("lm_cloud", [](const LmCloudOptions& o) { return MakeLmCloudSolver(o); });
}

}  // namespace internal
}  // namespace vo
