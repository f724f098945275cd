#include "mgso/util/thread_pool.h"

#include <atomic>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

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
  EXPECT_THROW(pool.ParallelFor(0, 100, 1,
                                [](int b, int) {
                                  if (b == 50) throw std::runtime_error("boom");
                                }),
               std::runtime_error);
}

}  // namespace
}  // namespace mgso
