#pragma once
// Wall-clock timing: a stopwatch, named accumulators, and a scoped timer that adds the
// time of a block to an accumulator. A TimingStats belongs to one thread (no locking).

#include <chrono>
#include <map>
#include <string>
#include <string_view>

namespace mgso {

class Stopwatch {
 public:
  using Clock = std::chrono::steady_clock;
  Stopwatch() : start_(Clock::now()) {}
  void Restart() { start_ = Clock::now(); }
  double ElapsedSeconds() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }
  double ElapsedMs() const { return 1e3 * ElapsedSeconds(); }
  // Milliseconds since the last lap (or the start), and starts the next lap.
  double LapMs() {
    const Clock::time_point now = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - start_).count();
    start_ = now;
    return ms;
  }

 private:
  Clock::time_point start_;
};

struct TimingEntry {
  int count = 0;
  double total_ms = 0.0;
  double max_ms = 0.0;
  double MeanMs() const { return count > 0 ? total_ms / count : 0.0; }
};

class TimingStats {
 public:
  void Add(std::string_view name, double ms);
  // Adds every entry of `other` (counts, totals, maxima).
  void Merge(const TimingStats& other);
  const std::map<std::string, TimingEntry, std::less<>>& entries() const { return entries_; }
  const TimingEntry* Find(std::string_view name) const;
  // One line per entry: "name: n=.. mean=..ms max=..ms total=..s".
  std::string Summary() const;

 private:
  std::map<std::string, TimingEntry, std::less<>> entries_;
};

// The process's peak resident set size so far, in MB (10⁶ bytes); 0 where unknown.
double PeakRssMb();

// CPU time the calling thread has used, in seconds (CLOCK_THREAD_CPUTIME_ID; 0 if the
// clock is unavailable).
double ThreadCpuSeconds();

class ScopedTimer {
 public:
  ScopedTimer(TimingStats& stats, std::string_view name) : stats_(stats), name_(name) {}
  ~ScopedTimer() { stats_.Add(name_, watch_.ElapsedMs()); }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  TimingStats& stats_;
  std::string name_;
  Stopwatch watch_;
};

}  // namespace mgso
