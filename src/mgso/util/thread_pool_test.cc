#include "mgso/util/thread_pool.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <numeric>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <sched.h>

#include "mgso/util/error.h"

namespace mgso {
namespace {

TEST(ThreadPool, ParallelForVisitsEveryIndexOnce) {
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    std::vector<std::atomic<int>> hits(1000);
    pool.ParallelFor(0, 1000, 7, [&](int b, int e) {
      for (int i = b; i < e; ++i) ++hits[i];
    });
    for (auto& h : hits) ASSERT_EQ(h.load(), 1);
  }
}

// 65537 threads crashed in the destructor; any count above kMaxThreads is refused up front.
TEST(ThreadPool, RefusesMoreThanMaxThreads) {
  EXPECT_THROW(ThreadPool(65537), InputError);
  EXPECT_THROW(ThreadPool(kMaxThreads + 1, "idle"), InputError);
  EXPECT_EQ(ThreadPool(kMaxThreads).num_threads(), kMaxThreads);
}

TEST(ThreadPool, ChunksAreDeterministicAndCoverTheRange) {
  ThreadPool pool(2);
  std::vector<int> begins(5, -1);
  std::vector<int> ends(5, -1);
  pool.ForEachChunk(3, 103, 5, [&](int c, int b, int e) {
    begins[c] = b;
    ends[c] = e;
  });
  EXPECT_EQ(begins[0], 3);
  EXPECT_EQ(ends[4], 103);
  for (int c = 0; c + 1 < 5; ++c) EXPECT_EQ(ends[c], begins[c + 1]);
  EXPECT_EQ(ThreadPool::ChunkBegin(3, 103, 5, 2), 43);
}

TEST(ThreadPool, ChunkedReductionIsBitwiseRepeatable) {
  std::vector<float> values(100000);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = 1.0f / (1.0f + i);
  auto reduce = [&](int threads) {
    ThreadPool pool(threads);
    std::vector<float> partial(8, 0.0f);
    pool.ForEachChunk(0, static_cast<int>(values.size()), 8, [&](int c, int b, int e) {
      for (int i = b; i < e; ++i) partial[c] += values[i];
    });
    return std::accumulate(partial.begin(), partial.end(), 0.0f);
  };
  const float one = reduce(1);
  EXPECT_EQ(one, reduce(2));
  EXPECT_EQ(one, reduce(2));
}

TEST(ThreadPool, ExceptionsPropagate) {
  ThreadPool pool(2);
  // Whatever the chunks (under ThreadSanitizer oneTBB pools run [0, 100) in one call).
  EXPECT_THROW(pool.ParallelFor(0, 100, 1,
                                [](int b, int e) {
                                  if (b <= 50 && 50 < e) throw std::runtime_error("boom");
                                }),
               std::runtime_error);
}

// Pools with their own workers at a lower scheduling class: the same contract.
TEST(ThreadPool, OwnWorkersVisitEveryIndexOnceAcrossManyLoops) {
  for (int threads : {2, 3}) {
    ThreadPool pool(threads, "idle");
    EXPECT_EQ(pool.num_threads(), threads);
    // Many short loops back to back: a worker that wakes late for one loop must not run
    // pieces of the next with the old loop's function.
    for (int loop = 0; loop < 2000; ++loop) {
      std::vector<std::atomic<int>> hits(37);
      pool.ParallelFor(0, 37, 1 + loop % 5, [&](int b, int e) {
        for (int i = b; i < e; ++i) hits[i] += 1 + loop;
      });
      for (auto& h : hits) ASSERT_EQ(h.load(), 1 + loop) << "loop " << loop;
    }
  }
}

TEST(ThreadPool, OwnWorkersGiveTheSameChunksAndReductions) {
  std::vector<float> values(100000);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = 1.0f / (1.0f + i);
  auto reduce = [&](ThreadPool& pool) {
    std::vector<float> partial(8, 0.0f);
    pool.ForEachChunk(0, static_cast<int>(values.size()), 8, [&](int c, int b, int e) {
      EXPECT_EQ(b, ThreadPool::ChunkBegin(0, static_cast<int>(values.size()), 8, c));
      for (int i = b; i < e; ++i) partial[c] += values[i];
    });
    return std::accumulate(partial.begin(), partial.end(), 0.0f);
  };
  ThreadPool inline_pool(1), own(2, "nice19");
  EXPECT_EQ(reduce(inline_pool), reduce(own));
}

TEST(ThreadPool, OwnWorkersPropagateExceptionsAndStayUsable) {
  ThreadPool pool(2, "idle");
  std::atomic<int> ran{0};
  EXPECT_THROW(pool.ParallelFor(0, 100, 1,
                                [&](int b, int e) {
                                  ran += e - b;
                                  if (b <= 50 && 50 < e) throw std::runtime_error("boom");
                                }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 100);  // every other piece still ran, once
  int sum = 0;
  std::mutex m;
  pool.ParallelFor(0, 10, 1, [&](int b, int e) {
    std::lock_guard lock(m);
    for (int i = b; i < e; ++i) sum += i;
  });
  EXPECT_EQ(sum, 45);
}

// The workers run at the pool's class, the calling thread keeps its own.
TEST(ThreadPool, OwnWorkersRunAtTheirSchedulingClass) {
  const int caller_policy = sched_getscheduler(0);
  const std::thread::id caller = std::this_thread::get_id();
  ThreadPool pool(2, "idle");
  std::mutex m;
  std::set<std::thread::id> threads;
  std::set<int> worker_policies;
  std::atomic<int> arrived{0};
  // Each of the two pieces waits (bounded) for the other, so that both threads take one.
  pool.ParallelFor(0, 2, 1, [&](int, int) {
    ++arrived;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (arrived.load() < 2 && std::chrono::steady_clock::now() < until) {
      std::this_thread::yield();
    }
    std::lock_guard lock(m);
    threads.insert(std::this_thread::get_id());
    if (std::this_thread::get_id() != caller) worker_policies.insert(sched_getscheduler(0));
  });
  ASSERT_EQ(threads.size(), 2u);
  EXPECT_EQ(worker_policies, std::set<int>{SCHED_IDLE});
  EXPECT_EQ(sched_getscheduler(0), caller_policy);
}

}  // namespace
}  // namespace mgso
