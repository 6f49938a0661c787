// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Umbrella header: the public API of vo.
#pragma once

#include "vo/camera.h"
#include "vo/config.h"
#include "vo/detector.h"
#include "vo/frame_state.h"
#include "vo/motion_solver.h"
#include "vo/outlier_rejector.h"
#include "vo/parallel.h"
#include "vo/pipeline.h"
#include "vo/plugin.h"
#include "vo/refiner.h"
#include "vo/registry.h"
#include "vo/status.h"
#include "vo/stereo_matcher.h"
#include "vo/tracker.h"
#include "vo/types.h"
