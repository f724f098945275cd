#pragma once
// A fixed-size worker pool for data-parallel loops, owned by the component that uses it
// (never global). Backed by a TBB task arena, so pools of different components do not
// oversubscribe each other's threads.
//
// Determinism: ForEachChunk splits a range into chunks whose boundaries depend only on
// the range and the chunk count, never on scheduling. Code that writes per-chunk results
// into per-chunk buffers and reduces them in chunk order is bit-for-bit repeatable.

#include <functional>
#include <memory>

namespace mgso {

class ThreadPool {
 public:
  // num_threads <= 0 means one per hardware thread. With 1 everything runs inline, and so
  // under ThreadSanitizer whatever the size (it cannot see into oneTBB's joins).
  explicit ThreadPool(int num_threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return num_threads_; }

  // Calls fn(chunk_begin, chunk_end) over [begin, end) split into pieces of about `grain`
  // items (dynamic load balancing). Blocks until all are done. Exceptions propagate.
  void ParallelFor(int begin, int end, int grain, const std::function<void(int, int)>& fn);

  // Calls fn(chunk_index, chunk_begin, chunk_end) for num_chunks equal chunks of
  // [begin, end) (deterministic boundaries, see above). Blocks until all are done.
  void ForEachChunk(int begin, int end, int num_chunks,
                    const std::function<void(int, int, int)>& fn);

  // The boundaries ForEachChunk uses: chunk c covers [ChunkBegin(c), ChunkBegin(c + 1)).
  static int ChunkBegin(int begin, int end, int num_chunks, int chunk);

 private:
  struct Impl;
  int num_threads_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mgso
