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
#include "vo/refiner.h"
#include "vo/stereo_matcher.h"
#include "vo/tracker.h"

#include "vo/detector/forstner.h"
#include "vo/detector/fast_grid.h"
#include "vo/stereo_matcher/pyramid_correlation.h"
#include "vo/stereo_matcher/brief_stereo.h"
#include "vo/tracker/predicted_correlation.h"
#include "vo/tracker/brief_temporal.h"
#include "vo/outlier_rejector/ransac_f.h"
#include "vo/outlier_rejector/rigidity.h"
#include "vo/outlier_rejector/residual_rigidity.h"
#include "vo/motion_solver/lm_cloud.h"
#include "vo/motion_solver/ml.h"
#include "vo/motion_solver/schonemann.h"
#include "vo/refiner/none.h"
#include "vo/refiner/window_ba.h"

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
  Add<Detector, ForstnerOptions>("forstner", [](const ForstnerOptions& o) { return MakeForstnerDetector(o); });
  Add<Detector, FastGridOptions>("fast_grid", [](const FastGridOptions& o) { return MakeFastGridDetector(o); });
  Add<StereoMatcher, PyramidCorrelationOptions>(
      "pyramid_correlation",
      [](const PyramidCorrelationOptions& o) { return MakePyramidCorrelationMatcher(o); });
  Add<StereoMatcher, BriefStereoOptions>(
      "brief_stereo", [](const BriefStereoOptions& o) { return MakeBriefStereoMatcher(o); });
  Add<Tracker, PredictedCorrelationOptions>(
      "predicted_correlation",
      [](const PredictedCorrelationOptions& o) { return MakePredictedCorrelationTracker(o); });
  Add<Tracker, BriefTemporalOptions>(
      "brief_temporal", [](const BriefTemporalOptions& o) { return MakeBriefTemporalTracker(o); });
  Add<OutlierRejector, RansacFOptions>("ransac_f",
                                       [](const RansacFOptions& o) { return MakeRansacFRejector(o); });
  Add<OutlierRejector, RigidityOptions>("rigidity",
                                        [](const RigidityOptions& o) { return MakeRigidityRejector(o); });
  Add<OutlierRejector, ResidualRigidityOptions>(
      "residual_rigidity",
      [](const ResidualRigidityOptions& o) { return MakeResidualRigidityRejector(o); });
  Add<MotionSolver, SchonemannOptions>("schonemann",
                                       [](const SchonemannOptions& o) { return MakeSchonemannSolver(o); });
  Add<MotionSolver, MlOptions>("ml", [](const MlOptions& o) { return MakeMlSolver(o); });
  Add<MotionSolver, LmCloudOptions>("lm_cloud", [](const LmCloudOptions& o) { return MakeLmCloudSolver(o); });
  Add<Refiner, NoRefinerOptions>("none", [](const NoRefinerOptions& o) { return MakeNoRefiner(o); });
  Add<Refiner, WindowBaOptions>("window_ba",
                                [](const WindowBaOptions& o) { return MakeWindowBaRefiner(o); });
}

}  // namespace internal
}  // namespace vo
