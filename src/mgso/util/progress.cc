#include "mgso/util/progress.h"

#include <cmath>
#include <utility>

#include <unistd.h>

namespace mgso {
namespace {

std::string FormatDuration(double seconds) {
  char buffer[32];
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  if (s >= 3600) {
    std::snprintf(buffer, sizeof(buffer), "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(buffer, sizeof(buffer), "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%lds", s);
  }
  return buffer;
}

}  // namespace

ProgressReporter::ProgressReporter(std::string label, std::optional<long> total, Options options,
                                   FILE* stream)
    : label_(std::move(label)), total_(total), options_(std::move(options)), stream_(stream) {
  enabled_ = options_.enabled.has_value() ? *options_.enabled
                                          : (stream_ != nullptr && isatty(fileno(stream_)) != 0);
  if (stream_ == nullptr) enabled_ = false;
}

ProgressReporter::ProgressReporter(std::string label, std::optional<long> total)
    : ProgressReporter(std::move(label), total, Options{}, stderr) {}

ProgressReporter::~ProgressReporter() { Finish(); }

std::string ProgressReporter::FormatLine(long done, double elapsed_s,
                                         std::string_view extra) const {
  const double rate = elapsed_s > 0 ? static_cast<double>(done) / elapsed_s : 0.0;
  char buffer[160];
  std::string line = label_;
  if (total_.has_value() && *total_ > 0) {
    const double fraction = static_cast<double>(done) / static_cast<double>(*total_);
    const double eta = rate > 0 ? static_cast<double>(*total_ - done) / rate : std::nan("");
    std::snprintf(buffer, sizeof(buffer), "  %ld/%ld %s (%.0f%%)  %.1f/s  ETA %s", done, *total_,
                  options_.unit.c_str(), 100.0 * fraction, rate, FormatDuration(eta).c_str());
  } else {
    std::snprintf(buffer, sizeof(buffer), "  %ld %s  %.1f/s  %s", done, options_.unit.c_str(), rate,
                  FormatDuration(elapsed_s).c_str());
  }
  line += buffer;
  if (!extra.empty()) {
    line += " | ";
    line += extra;
  }
  return line;
}

void ProgressReporter::Update(long done, std::string_view extra) {
  done_ = done;
  last_extra_ = std::string(extra);
  if (!enabled_ || finished_) return;
  const double now = watch_.ElapsedSeconds();
  if (now - last_draw_s_ < options_.min_interval_s) return;
  last_draw_s_ = now;
  Draw(extra);
}

void ProgressReporter::Draw(std::string_view extra) {
  const std::string line = FormatLine(done_, watch_.ElapsedSeconds(), extra);
  // \r returns to the line start; \033[K clears what a longer previous line left.
  std::fprintf(stream_, "\r%s\033[K", line.c_str());
  std::fflush(stream_);
}

void ProgressReporter::Finish() {
  if (finished_) return;
  finished_ = true;
  if (!enabled_) return;
  Draw(last_extra_);
  std::fputc('\n', stream_);
  std::fflush(stream_);
}

}  // namespace mgso
