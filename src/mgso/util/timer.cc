#include "mgso/util/timer.h"

#include <algorithm>
#include <cstdio>

#include <sys/resource.h>
#include <time.h>

namespace mgso {

double PeakRssMb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return static_cast<double>(usage.ru_maxrss) * 1024.0 / 1e6;  // ru_maxrss is in KiB (Linux)
}

double ThreadCpuSeconds() {
  timespec t{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) != 0) return 0.0;
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void TimingStats::Add(std::string_view name, double ms) {
  auto it = entries_.find(name);
  if (it == entries_.end()) it = entries_.emplace(std::string(name), TimingEntry{}).first;
  TimingEntry& entry = it->second;
  ++entry.count;
  entry.total_ms += ms;
  entry.max_ms = std::max(entry.max_ms, ms);
}

void TimingStats::Merge(const TimingStats& other) {
  for (const auto& [name, e] : other.entries_) {
    auto it = entries_.find(name);
    if (it == entries_.end()) it = entries_.emplace(name, TimingEntry{}).first;
    it->second.count += e.count;
    it->second.total_ms += e.total_ms;
    it->second.max_ms = std::max(it->second.max_ms, e.max_ms);
  }
}

const TimingEntry* TimingStats::Find(std::string_view name) const {
  const auto it = entries_.find(name);
  return it == entries_.end() ? nullptr : &it->second;
}

std::string TimingStats::Summary() const {
  std::string out;
  char line[256];
  for (const auto& [name, e] : entries_) {
    std::snprintf(line, sizeof(line), "%s: n=%d mean=%.3fms max=%.3fms total=%.3fs\n", name.c_str(),
                  e.count, e.MeanMs(), e.max_ms, e.total_ms / 1e3);
    out += line;
  }
  return out;
}

}  // namespace mgso
