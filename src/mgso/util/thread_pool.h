#pragma once
// A fixed-size worker pool for data-parallel loops, owned by the component that uses it
// (never global). Backed by a TBB task arena, so pools of different components do not
// oversubscribe each other's threads; or, for a pool whose workers must run at a lower
// scheduling class (the online mapper's, SCHED_IDLE beside the real-time tracker), by its own
// threads at that class: oneTBB's workers are shared by every arena, and an unprivileged
// thread put in SCHED_IDLE cannot leave it again.
//
// Determinism: ForEachChunk splits a range into chunks whose boundaries depend only on
// the range and the chunk count, never on scheduling. Code that writes per-chunk results
// into per-chunk buffers and reduces them in chunk order is bit-for-bit repeatable.

#include <functional>
#include <memory>
#include <string_view>

namespace mgso {

// The most threads a pool (and every num_threads option) may ask for: far above the cores of
// any machine this runs on, and far below the thousands of threads a typo (65537) would try to
// start until the system refuses one.
inline constexpr int kMaxThreads = 256;

class ThreadPool {
 public:
  // num_threads <= 0 means one per hardware thread; above kMaxThreads is an InputError. With 1
  // everything runs inline, and so do the oneTBB pools under ThreadSanitizer whatever their size
  // (it cannot see into oneTBB's joins); pools with their own workers keep them there (plain
  // threads, which it sees).
  //
  // worker_priority: a scheduling class of thread_priority.h. "normal" uses oneTBB's workers;
  // any other starts num_threads − 1 threads of this pool's own at that class (the calling
  // thread is the last worker and keeps its own class). Work is claimed piece by piece, so
  // a worker the kernel leaves waiting delays a loop by at most the piece it holds.
  explicit ThreadPool(int num_threads = 0, std::string_view worker_priority = "normal");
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
  class OwnWorkers;
  // Runs task(0) … task(num_tasks − 1), each once, on the pool's threads and the caller's.
  void Run(int num_tasks, const std::function<void(int)>& task);

  int num_threads_;
  std::unique_ptr<Impl> impl_;               // oneTBB's workers, or
  std::unique_ptr<OwnWorkers> own_workers_;  // this pool's own
};

}  // namespace mgso
