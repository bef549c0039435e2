#include "core/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace fdb::core {
namespace {

class ThreadPoolSizes : public ::testing::TestWithParam<int> {};

TEST_P(ThreadPoolSizes, EveryIndexExactlyOnceAcrossManyCalls) {
  ThreadPool pool(GetParam());
  EXPECT_EQ(pool.size(), std::max(1, GetParam()));
  for (size_t n : {0u, 1u, 3u, 1000u, 17u}) {
    std::vector<std::atomic<int>> visits(n);
    std::vector<std::atomic<int>> by_worker(static_cast<size_t>(pool.size()));
    pool.ParallelFor(n, [&](size_t i, int worker) {
      ASSERT_GE(worker, 0);
      ASSERT_LT(worker, pool.size());
      visits[i].fetch_add(1);
      by_worker[static_cast<size_t>(worker)].fetch_add(1);
    });
    for (size_t i = 0; i < n; ++i) ASSERT_EQ(visits[i].load(), 1) << "index " << i << " n " << n;
    int total = 0;
    for (auto& c : by_worker) total += c.load();
    EXPECT_EQ(total, static_cast<int>(n));
  }
}

TEST_P(ThreadPoolSizes, ExceptionPropagatesAndPoolStaysUsable) {
  ThreadPool pool(GetParam());
  std::atomic<int> ran{0};
  EXPECT_THROW(pool.ParallelFor(200,
                                [&](size_t i, int) {
                                  ran.fetch_add(1);
                                  if (i == 7) throw std::runtime_error("boom at 7");
                                }),
               std::runtime_error);
  EXPECT_GE(ran.load(), 1);
  try {
    pool.ParallelFor(10, [](size_t i, int) {
      if (i == 3) throw std::invalid_argument("three");
    });
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "three");
  }
  std::atomic<int> count{0};
  pool.ParallelFor(100, [&](size_t, int) { count.fetch_add(1); });
  EXPECT_EQ(count.load(), 100);
}

INSTANTIATE_TEST_SUITE_P(Threads, ThreadPoolSizes, ::testing::Values(0, 1, 2, 4));

TEST(ThreadPool, SingleThreadRunsInlineInOrderOnWorkerZero) {
  ThreadPool pool(1);
  std::vector<size_t> order;
  const auto caller = std::this_thread::get_id();
  pool.ParallelFor(5, [&](size_t i, int worker) {
    EXPECT_EQ(worker, 0);
    EXPECT_EQ(std::this_thread::get_id(), caller);
    order.push_back(i);
  });
  EXPECT_EQ(order, (std::vector<size_t>{0, 1, 2, 3, 4}));
}

TEST(ThreadPoolDeathTest, NestedParallelForAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        ThreadPool pool(2);
        pool.ParallelFor(4, [&](size_t, int) { pool.ParallelFor(2, [](size_t, int) {}); });
      },
      "not reentrant");
}

TEST(ThreadPool, HardwareThreadsIsPositive) { EXPECT_GE(HardwareThreads(), 1); }

}  // namespace
}  // namespace fdb::core
