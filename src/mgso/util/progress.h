#pragma once
// A one-line progress report for long runs: "label  120/300 frames  28.3/s  ETA 6s | extra".
// It redraws the line on a terminal at most every `min_interval_s`, and stays quiet when
// the stream is not a terminal (log files, CI) unless forced.

#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

#include "mgso/util/timer.h"

namespace mgso {

class ProgressReporter {
 public:
  struct Options {
    std::string unit = "frames";
    double min_interval_s = 0.25;  // Redraw at most 4 times a second.
    // nullopt: show only if the stream is a terminal; true/false force it on/off.
    std::optional<bool> enabled;
  };

  // total: number of work items if known (for the percentage and ETA).
  ProgressReporter(std::string label, std::optional<long> total, Options options, FILE* stream);
  ProgressReporter(std::string label, std::optional<long> total);
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  // `done` items finished so far; `extra` is appended after a bar (e.g. "kf 12 | 3.1k gauss").
  void Update(long done, std::string_view extra = {});
  // Draws the final state and ends the line (idempotent; also done by the destructor).
  void Finish();

  bool enabled() const { return enabled_; }
  // The text of the line for the given state (exposed for tests).
  std::string FormatLine(long done, double elapsed_s, std::string_view extra) const;

 private:
  void Draw(std::string_view extra);

  std::string label_;
  std::optional<long> total_;
  Options options_;
  FILE* stream_;
  bool enabled_;
  bool finished_ = false;
  long done_ = 0;
  std::string last_extra_;
  Stopwatch watch_;
  double last_draw_s_ = -1e9;
};

}  // namespace mgso
