#include "mgso/util/thread_pool.h"

#include <algorithm>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "mgso/util/error.h"

namespace mgso {

struct ThreadPool::Impl {
  explicit Impl(int threads) : arena(threads) {}
  tbb::task_arena arena;
};

namespace {

// oneTBB is not built with ThreadSanitizer, so its joins would look like races in the code
// that runs on its workers: under TSan every pool runs its work inline, whatever its size
// (num_threads() still reports the size asked for; results do not depend on it).
#if defined(__SANITIZE_THREAD__)
constexpr bool kSanitizingThreads = true;
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
constexpr bool kSanitizingThreads = true;
#else
constexpr bool kSanitizingThreads = false;
#endif
#else
constexpr bool kSanitizingThreads = false;
#endif

}  // namespace

ThreadPool::ThreadPool(int num_threads) {
  if (num_threads <= 0) {
    num_threads = kSanitizingThreads
                      ? 1
                      : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  }
  num_threads_ = num_threads;
  if (num_threads_ > 1 && !kSanitizingThreads) impl_ = std::make_unique<Impl>(num_threads_);
}

ThreadPool::~ThreadPool() = default;

void ThreadPool::ParallelFor(int begin, int end, int grain,
                             const std::function<void(int, int)>& fn) {
  if (end <= begin) return;
  grain = std::max(1, grain);
  if (!impl_ || end - begin <= grain) {
    fn(begin, end);
    return;
  }
  impl_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(begin, end, static_cast<size_t>(grain)),
                      [&](const tbb::blocked_range<int>& r) { fn(r.begin(), r.end()); });
  });
}

int ThreadPool::ChunkBegin(int begin, int end, int num_chunks, int chunk) {
  const long long n = end - begin;
  return begin + static_cast<int>(n * chunk / num_chunks);
}

void ThreadPool::ForEachChunk(int begin, int end, int num_chunks,
                              const std::function<void(int, int, int)>& fn) {
  MGSO_CHECK(num_chunks > 0, "num_chunks must be positive");
  if (end < begin) end = begin;
  auto run_chunk = [&](int c) {
    fn(c, ChunkBegin(begin, end, num_chunks, c), ChunkBegin(begin, end, num_chunks, c + 1));
  };
  if (!impl_ || num_chunks == 1) {
    for (int c = 0; c < num_chunks; ++c) run_chunk(c);
    return;
  }
  impl_->arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, num_chunks, 1),
                      [&](const tbb::blocked_range<int>& r) {
                        for (int c = r.begin(); c < r.end(); ++c) run_chunk(c);
                      });
  });
}

}  // namespace mgso
