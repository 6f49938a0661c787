// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The one pattern every stage call of the pipeline follows: time the call,
// record its StageSummary, and turn an error into "<kind> <name>: <why>".
#pragma once

#include <chrono>
#include <string>
#include <utility>

#include "vo/stage.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {
namespace internal {

using Clock = std::chrono::steady_clock;

inline double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Appends the summary of one stage call to `summaries`.
void AddStageSummary(const Stage& stage, const char* kind, const std::string& tag, double ms,
                     int in, int out, const std::string& message,
                     std::vector<StageSummary>* summaries);

/// Runs `call()` (returning Status), records its summary (`in` items in,
/// `count()` out, after the call) and returns OK or the error, its message
/// prefixed with "<kind> <name>: ".
template <class Call, class Count>
Status CallStage(const Stage& stage, const char* kind, const std::string& tag, int in,
                 std::vector<StageSummary>* summaries, Call&& call, Count&& count) {
  const Clock::time_point t0 = Clock::now();
  const Status st = std::forward<Call>(call)();
  AddStageSummary(stage, kind, tag, MsSince(t0), in, std::forward<Count>(count)(),
                  st.ok() ? std::string() : st.message(), summaries);
  if (st.ok()) return st;
  return Status(st.code(), std::string(kind) + " " + stage.name() + ": " + st.message());
}

}  // namespace internal
}  // namespace vo
