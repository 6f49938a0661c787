// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/parallel.h"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace vo {
namespace {

class SerialRunner final : public TaskRunner {
 public:
  int threads() const override { return 1; }
  void Run(int n, const std::function<void(int)>& task) const override {
    for (int i = 0; i < n; ++i) task(i);
  }
};

// Persistent workers; one batch of tasks at a time. The calling thread takes
// tasks too, so `threads` tasks run at once. Which thread runs a task varies,
// what it writes does not. A worker that finished a batch spins for a short
// while before it sleeps, and the caller spins before it waits for the last
// task: a stage issues several batches per frame with little serial work
// between them, and waking a sleeping thread costs tens of microseconds on
// a VM, as much as a small batch.
class PoolRunner final : public TaskRunner {
 public:
  explicit PoolRunner(int threads) : threads_(threads) {
    workers_.reserve(static_cast<std::size_t>(threads - 1));
    for (int k = 0; k + 1 < threads; ++k) workers_.emplace_back([this] { WorkerLoop(); });
  }
  ~PoolRunner() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      published_.store(~std::uint64_t{0});
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }

  int threads() const override { return threads_; }

  void Run(int n, const std::function<void(int)>& task) const override {
    if (n <= 0) return;
    // Nested (from a task) or concurrent use: run here, one after another.
    bool expected = false;
    if (n == 1 || !busy_.compare_exchange_strong(expected, true)) {
      for (int i = 0; i < n; ++i) task(i);
      return;
    }
    std::uint64_t batch = 0;
    bool wake = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      task_ = &task;
      n_ = n;
      next_ = 0;
      unfinished_ = n;
      remaining_.store(n);
      error_ = nullptr;
      batch = ++batch_;
      published_.store(batch);
      wake = sleepers_ > 0;
    }
    if (wake) wake_.notify_all();
    Work(batch);
    SpinUntil([this] { return remaining_.load() == 0; });
    std::exception_ptr error;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [this] { return unfinished_ == 0; });
      task_ = nullptr;
      error = error_;
    }
    busy_.store(false);
    if (error) std::rethrow_exception(error);
  }

 private:
  static constexpr std::chrono::microseconds kSpin{100};

  // Busy-waits until done() or kSpin passed; true when done().
  template <class Done>
  static bool SpinUntil(Done&& done) {
    const auto until = std::chrono::steady_clock::now() + kSpin;
    for (int k = 0;; ++k) {
      if (done()) return true;
      if ((k & 63) == 63 && std::chrono::steady_clock::now() > until) return false;
      std::this_thread::yield();
    }
  }

  // Takes tasks of batch `batch` until none is left. Indices are handed out
  // under the lock (a batch has a few coarse tasks); a worker that wakes late
  // finds its batch gone and takes nothing.
  void Work(std::uint64_t batch) const {
    for (;;) {
      const std::function<void(int)>* task = nullptr;
      int i = 0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (batch_ != batch || task_ == nullptr || next_ >= n_) return;
        i = next_++;
        task = task_;
      }
      std::exception_ptr error;
      try {
        (*task)(i);
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mutex_);
      if (error && !error_) error_ = error;
      remaining_.fetch_sub(1);
      if (--unfinished_ == 0) done_.notify_all();
    }
  }

  void WorkerLoop() const {
    std::uint64_t seen = 0;
    for (;;) {
      SpinUntil([&] { return published_.load() != seen; });
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ++sleepers_;
        wake_.wait(lock, [&] { return stop_ || (batch_ != seen && task_ != nullptr); });
        --sleepers_;
        if (stop_) return;
        seen = batch_;
      }
      Work(seen);
    }
  }

  const int threads_;
  std::vector<std::thread> workers_;
  mutable std::atomic<bool> busy_{false};
  mutable std::atomic<std::uint64_t> published_{0};  // the last batch (spinning workers read it)
  mutable std::atomic<int> remaining_{0};            // tasks of the batch not finished (spin)
  // Guarded by mutex_:
  mutable std::mutex mutex_;
  mutable std::condition_variable wake_, done_;
  mutable const std::function<void(int)>* task_ = nullptr;
  mutable int n_ = 0;
  mutable int next_ = 0;
  mutable int unfinished_ = 0;
  mutable int sleepers_ = 0;
  mutable std::uint64_t batch_ = 0;
  mutable std::exception_ptr error_;
  bool stop_ = false;
};

}  // namespace

const TaskRunner& SerialTaskRunner() {
  static const SerialRunner runner;
  return runner;
}

std::unique_ptr<TaskRunner> MakeTaskRunner(int threads) {
  if (threads <= 1) return std::make_unique<SerialRunner>();
  return std::make_unique<PoolRunner>(threads);
}

}  // namespace vo
