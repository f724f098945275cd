#include "mgso/util/thread_pool.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "mgso/util/error.h"
#include "mgso/util/thread_priority.h"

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

struct PieceRange {
  int begin, end, piece;
};

}  // namespace

// num_workers threads at one scheduling class, and the caller: a loop is a Job of numbered
// tasks that every thread claims one at a time from a shared counter. The caller waits
// until every task has run and no worker still holds the Job (it lives on the caller's
// stack). Visible to ThreadSanitizer (plain std::thread and mutex), unlike oneTBB's joins.
//
// Waits sleep at once (no spinning: at SCHED_IDLE a spinning helper would take the CPU time
// of the other idle-class threads, the densification's; spinning for 50 or 500 µs gained
// nothing in mgso_splat_training_bench either).
class ThreadPool::OwnWorkers {
 public:
  OwnWorkers(int num_workers, std::string priority) {
    threads_.reserve(static_cast<std::size_t>(num_workers));
    for (int i = 0; i < num_workers; ++i) {
      threads_.emplace_back([this, priority] {
        SetThisThreadsPriority(priority);
        Serve();
      });
    }
  }

  ~OwnWorkers() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    threads_.clear();  // joins
  }

  void Run(int num_tasks, const std::function<void(int)>& task) {
    Job job{&task, num_tasks};
    {
      std::lock_guard lock(mutex_);
      // A loop inside one of this pool's tasks would wait for itself.
      MGSO_CHECK(job_ == nullptr, "a loop nested in a loop of the same pool");
      job_ = &job;
      done_ = 0;
      ++generation_;
    }
    wake_.notify_all();
    const int ran = Claim(job);
    std::unique_lock lock(mutex_);
    done_ += ran;
    finished_.wait(lock, [&] { return done_ == num_tasks && active_ == 0; });
    job_ = nullptr;
    const std::exception_ptr error = std::exchange(error_, nullptr);
    lock.unlock();
    if (error) std::rethrow_exception(error);
  }

 private:
  struct Job {
    const std::function<void(int)>* task;
    int num_tasks;
    std::atomic<int> next{0};
  };

  void Serve() {
    std::uint64_t seen = 0;
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || (job_ != nullptr && generation_ != seen); });
      if (stop_) return;
      seen = generation_;
      Job& job = *job_;
      const int num_tasks = job.num_tasks;
      ++active_;
      lock.unlock();
      const int ran = Claim(job);
      lock.lock();
      --active_;
      done_ += ran;
      if (done_ == num_tasks && active_ == 0) finished_.notify_one();
    }
  }

  // Runs tasks until none is left; returns how many ran here. The first exception is kept
  // for the caller; the other tasks still run (every task runs exactly once).
  int Claim(Job& job) {
    int ran = 0;
    for (int i; (i = job.next.fetch_add(1, std::memory_order_relaxed)) < job.num_tasks; ++ran) {
      try {
        (*job.task)(i);
      } catch (...) {
        std::lock_guard lock(mutex_);
        if (!error_) error_ = std::current_exception();
      }
    }
    return ran;
  }

  std::mutex mutex_;
  std::condition_variable wake_;      // a new Job, or stop
  std::condition_variable finished_;  // the last task of a Job has run
  Job* job_ = nullptr;
  std::uint64_t generation_ = 0;
  int active_ = 0;  // workers inside the current Job
  int done_ = 0;    // its tasks that have run
  bool stop_ = false;
  std::exception_ptr error_;
  std::vector<std::jthread> threads_;  // last: joined first
};

ThreadPool::ThreadPool(int num_threads, std::string_view worker_priority) {
  MGSO_CHECK(IsThreadPriority(worker_priority), "unknown thread priority " << worker_priority);
  // Options are validated before a pool is made; this is the backstop for a caller that did
  // not (a pool of 65537 threads crashed in its destructor).
  if (num_threads > kMaxThreads) {
    throw InputError("thread count " + std::to_string(num_threads),
                     "must be at most " + std::to_string(kMaxThreads));
  }
  const bool own = worker_priority != "normal";
  if (num_threads <= 0) {
    num_threads = kSanitizingThreads && !own
                      ? 1
                      : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  }
  num_threads_ = num_threads;
  if (num_threads_ <= 1) return;
  if (own) {
    own_workers_ = std::make_unique<OwnWorkers>(num_threads_ - 1, std::string(worker_priority));
  } else if (!kSanitizingThreads) {
    impl_ = std::make_unique<Impl>(num_threads_);
  }
}

ThreadPool::~ThreadPool() = default;

void ThreadPool::Run(int num_tasks, const std::function<void(int)>& task) {
  own_workers_->Run(num_tasks, task);
}

void ThreadPool::ParallelFor(int begin, int end, int grain,
                             const std::function<void(int, int)>& fn) {
  if (end <= begin) return;
  grain = std::max(1, grain);
  if ((!impl_ && !own_workers_) || end - begin <= grain) {
    fn(begin, end);
    return;
  }
  if (own_workers_) {
    // Contiguous pieces of at least `grain` items, about 8 per thread: enough to balance
    // the load, and neighbouring items (a tile's image rows beside the next tile's) mostly
    // stay on one thread, as with oneTBB's range splitting.
    const long long n = static_cast<long long>(end) - begin;
    const long long piece =
        std::max<long long>(grain, (n + 8LL * num_threads_ - 1) / (8LL * num_threads_));
    const int pieces = static_cast<int>((n + piece - 1) / piece);
    const std::function<void(int, int)>* body = &fn;
    const PieceRange range{begin, end, static_cast<int>(piece)};
    Run(pieces, [body, &range](int k) {
      const int first = range.begin + k * range.piece;
      (*body)(first, first + std::min(range.piece, range.end - first));
    });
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
  if ((!impl_ && !own_workers_) || num_chunks == 1) {
    for (int c = 0; c < num_chunks; ++c) run_chunk(c);
    return;
  }
  if (own_workers_) {
    Run(num_chunks, run_chunk);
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
