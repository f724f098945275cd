#pragma once
// A bounded multi-producer multi-consumer FIFO for handing value messages between threads
// (tracker -> mapper). Values are moved in and out; no references to queued items escape.
//
// Shutdown: Close() wakes every waiter. After it, pushes fail and pops return what is
// left, then std::nullopt. The producer that must never block (the tracker) uses TryPush
// or PushDropOldest; the consumer blocks in Pop or polls with PopFor.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>

#include "mgso/util/error.h"

namespace mgso {

template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) {
    MGSO_CHECK(capacity > 0, "queue capacity must be positive");
  }
  BoundedQueue(const BoundedQueue&) = delete;
  BoundedQueue& operator=(const BoundedQueue&) = delete;

  // Blocks while the queue is full. Returns false (and drops the value) if closed.
  bool Push(T value) {
    std::unique_lock lock(mutex_);
    not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
    if (closed_) return false;
    items_.push_back(std::move(value));
    lock.unlock();
    not_empty_.notify_one();
    return true;
  }

  // Never blocks. Returns false if the queue is full or closed.
  bool TryPush(T value) {
    {
      std::lock_guard lock(mutex_);
      if (closed_ || items_.size() >= capacity_) return false;
      items_.push_back(std::move(value));
    }
    not_empty_.notify_one();
    return true;
  }

  // Never blocks, not even on the lock: moves `value` in and returns true when the queue
  // has room and no other thread holds the lock; otherwise leaves `value` as it was and
  // returns false. For a producer that must not wait on a low-priority consumer (one
  // preempted inside Pop would otherwise hold the producer up).
  bool TryMoveIn(T& value) {
    {
      std::unique_lock lock(mutex_, std::try_to_lock);
      if (!lock.owns_lock() || closed_ || items_.size() >= capacity_) return false;
      items_.push_back(std::move(value));
    }
    not_empty_.notify_one();
    return true;
  }

  // Never blocks: when full, the oldest item is discarded to make room. Returns the number
  // of items discarded (0 or 1); returns 0 and drops `value` if closed.
  std::size_t PushDropOldest(T value) {
    std::size_t dropped = 0;
    {
      std::lock_guard lock(mutex_);
      if (closed_) return 0;
      if (items_.size() >= capacity_) {
        items_.pop_front();
        dropped = 1;
      }
      items_.push_back(std::move(value));
    }
    not_empty_.notify_one();
    return dropped;
  }

  // Waits until every item pushed so far has been taken; false when closed. For a single
  // producer that hands over one item at a time, on demand.
  bool WaitUntilEmpty() {
    std::unique_lock lock(mutex_);
    not_full_.wait(lock, [&] { return closed_ || items_.empty(); });
    return !closed_;
  }

  // Blocks until an item is available; std::nullopt once closed and drained.
  std::optional<T> Pop() {
    std::unique_lock lock(mutex_);
    not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
    return TakeFrontLocked(lock);
  }

  // Waits at most `timeout`; std::nullopt on timeout or when closed and drained.
  template <typename Rep, typename Period>
  std::optional<T> PopFor(std::chrono::duration<Rep, Period> timeout) {
    std::unique_lock lock(mutex_);
    not_empty_.wait_for(lock, timeout, [&] { return closed_ || !items_.empty(); });
    return TakeFrontLocked(lock);
  }

  std::optional<T> TryPop() {
    std::unique_lock lock(mutex_);
    return TakeFrontLocked(lock);
  }

  void Close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    not_empty_.notify_all();
    not_full_.notify_all();
  }

  bool closed() const {
    std::lock_guard lock(mutex_);
    return closed_;
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size();
  }
  std::size_t capacity() const { return capacity_; }

 private:
  std::optional<T> TakeFrontLocked(std::unique_lock<std::mutex>& lock) {
    if (items_.empty()) return std::nullopt;
    std::optional<T> value(std::move(items_.front()));
    items_.pop_front();
    const bool empty = items_.empty();
    lock.unlock();
    // A WaitUntilEmpty waiter and a Push waiter may both wait on not_full_.
    if (empty) {
      not_full_.notify_all();
    } else {
      not_full_.notify_one();
    }
    return value;
  }

  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_;
  std::condition_variable not_full_;
  std::deque<T> items_;  // guarded by mutex_
  bool closed_ = false;  // guarded by mutex_
};

}  // namespace mgso
