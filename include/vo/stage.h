// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The common base of every pipeline stage.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "vo/parallel.h"

namespace vo {

/// Base of Detector, StereoMatcher, Tracker, OutlierRejector and MotionSolver.
/// Stages are non-copyable, owned by a Pipeline through unique_ptr, and are NOT
/// thread-safe: one instance serves one pipeline (they may keep per-sequence
/// state such as adaptive thresholds). Different instances are independent.
class Stage {
 public:
  Stage() = default;
  Stage(const Stage&) = delete;
  Stage& operator=(const Stage&) = delete;
  virtual ~Stage() = default;

  /// The registry name of the implementation ("forstner").
  virtual std::string name() const = 0;
  /// Writes the effective options (defaults included) into the open map of
  /// `fs`, for the effective-config dump. Default: nothing.
  virtual void WriteOptions(cv::FileStorage* fs) const { (void)fs; }
  /// Number of image pyramid levels (level 0 = full resolution, each next
  /// level halves the size) this stage reads from FrameState. Default 1.
  virtual int RequiredPyramidLevels() const { return 1; }
  /// Clears per-sequence state (e.g. adaptive thresholds). Default: nothing.
  virtual void Reset() {}

  /// Where the stage may run independent parts of one call at once (the
  /// pipeline's `threads:`; nullptr: one after another). Not owned; it must
  /// outlive the stage's calls. A stage that uses it returns the same output,
  /// byte for byte, for any runner (vo/parallel.h).
  void SetTaskRunner(const TaskRunner* runner) { task_runner_ = runner; }

 protected:
  const TaskRunner& task_runner() const {
    return task_runner_ != nullptr ? *task_runner_ : SerialTaskRunner();
  }

 private:
  const TaskRunner* task_runner_ = nullptr;
};

}  // namespace vo
