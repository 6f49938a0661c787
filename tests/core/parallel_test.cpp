// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/parallel.h"

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace vo {
namespace {

TEST(TaskRunner, RunsEveryTaskExactlyOnceForAnyThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    const std::unique_ptr<TaskRunner> runner = MakeTaskRunner(threads);
    EXPECT_EQ(runner->threads(), threads);
    // Many short batches in a row: a worker that wakes late must not take a
    // task of the next batch twice, nor miss one.
    for (int batch = 0; batch < 2000; ++batch) {
      const int n = batch % 7;
      std::vector<int> hits(static_cast<std::size_t>(n), 0);
      runner->Run(n, [&](int i) { ++hits[static_cast<std::size_t>(i)]; });
      for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i], 1) << threads << " threads, batch " << batch;
    }
  }
}

TEST(TaskRunner, UsesMoreThanOneThreadWhenAsked) {
  const std::unique_ptr<TaskRunner> runner = MakeTaskRunner(2);
  // Two tasks that each wait for the other: only possible on two threads.
  std::atomic<int> arrived{0};
  runner->Run(2, [&](int) {
    ++arrived;
    while (arrived.load() < 2) std::this_thread::yield();
  });
  EXPECT_EQ(arrived.load(), 2);
}

TEST(TaskRunner, SerialRunsInOrderOnTheCallingThread) {
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<int> order;
  SerialTaskRunner().Run(5, [&](int i) {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    order.push_back(i);
  });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(SerialTaskRunner().threads(), 1);
  EXPECT_EQ(MakeTaskRunner(0)->threads(), 1);
}

TEST(TaskRunner, NestedRunCompletesInsideTheTask) {
  const std::unique_ptr<TaskRunner> runner = MakeTaskRunner(2);
  std::vector<int> sums(4, 0);
  runner->Run(4, [&](int i) {
    std::vector<int> inner(3, 0);
    runner->Run(3, [&](int j) { inner[static_cast<std::size_t>(j)] = i * 10 + j; });
    sums[static_cast<std::size_t>(i)] = inner[0] + inner[1] + inner[2];
  });
  EXPECT_EQ(sums, (std::vector<int>{3, 33, 63, 93}));
}

TEST(TaskRunner, AnExceptionReachesTheCallerAfterTheOtherTasks) {
  const std::unique_ptr<TaskRunner> runner = MakeTaskRunner(3);
  std::atomic<int> done{0};
  EXPECT_THROW(runner->Run(6,
                           [&](int i) {
                             if (i == 2) throw std::runtime_error("task 2");
                             ++done;
                           }),
               std::runtime_error);
  EXPECT_EQ(done.load(), 5);
  // The runner is usable afterwards.
  std::atomic<int> again{0};
  runner->Run(4, [&](int) { ++again; });
  EXPECT_EQ(again.load(), 4);
}

}  // namespace
}  // namespace vo
