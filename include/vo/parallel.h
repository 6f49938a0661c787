// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Independent work run at once (issue 17, `pipeline: threads:`). A Pipeline
// owns one TaskRunner and hands it to every stage (Stage::SetTaskRunner); a
// stage that splits its work into tasks writes each task's result to its own
// slot and combines them in index order afterwards, so its output is byte for
// byte the same for any thread count.
#pragma once

#include <functional>
#include <memory>

namespace vo {

/// Runs `task(0) ... task(n - 1)`, at most threads() of them at once, and
/// returns when all have returned. The tasks must not depend on the order in
/// which they run, nor throw (an exception escaping a task is rethrown on the
/// calling thread after the others finished). A Run() issued from inside a
/// task runs its tasks one after another on that task's thread.
class TaskRunner {
 public:
  TaskRunner() = default;
  TaskRunner(const TaskRunner&) = delete;
  TaskRunner& operator=(const TaskRunner&) = delete;
  virtual ~TaskRunner() = default;

  /// Tasks that may run at once (1: one after another on the calling thread).
  virtual int threads() const = 0;
  virtual void Run(int n, const std::function<void(int)>& task) const = 0;
};

/// How many contiguous chunks to split n items into for `runner`: 1 on a
/// serial runner, else up to 4 per thread (the runner hands chunks to free
/// threads, which evens out chunks of unequal cost) with at least
/// min_per_chunk items each. A stage whose items are independent and whose
/// chunks are joined in order gives the same output for any chunk count.
inline int TaskChunks(const TaskRunner& runner, int n, int min_per_chunk) {
  if (runner.threads() <= 1 || min_per_chunk <= 0) return 1;
  const int by_size = n / min_per_chunk;
  const int by_threads = 4 * runner.threads();
  return by_size < 1 ? 1 : (by_size < by_threads ? by_size : by_threads);
}

/// Splits [0, n) into `chunks` contiguous ranges, chunk c = [n c / chunks,
/// n (c + 1) / chunks), and runs range(c, begin, end) for each as one task
/// of `runner` (chunks from TaskChunks; the caller sizes per-chunk slots).
inline void RunChunks(const TaskRunner& runner, int n, int chunks,
                      const std::function<void(int, int, int)>& range) {
  runner.Run(chunks, [&](int c) { range(c, n * c / chunks, n * (c + 1) / chunks); });
}

/// The runner of `threads: 1`: every task on the calling thread, in order.
const TaskRunner& SerialTaskRunner();

/// A runner with threads - 1 worker threads (started here, joined by its
/// destructor) plus the calling thread; threads <= 1 gives a serial runner.
std::unique_ptr<TaskRunner> MakeTaskRunner(int threads);

}  // namespace vo
