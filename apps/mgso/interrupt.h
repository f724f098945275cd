#pragma once
// Stopping a command from outside: Ctrl-C (SIGINT), SIGTERM (what `timeout`, containers and
// batch schedulers send) and SIGHUP (a closed terminal) all ask the command to stop: it
// stops reading input, writes every output for what it processed, and exits with
// 128 + the signal's number (130 for SIGINT). A second signal stops the process at once
// with that status: every output is written atomically (mgso/util/atomic_file.h), so what
// is already on disk stays whole. (One within 100 ms of the first counts as the same
// request: `timeout` sends its signal to the command and to its process group.)

#include <atomic>

namespace mgso::app {

// Installs the handlers for its lifetime (one at a time), then restores the previous ones.
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

  // Set once a signal has arrived; for the library's stop options.
  const std::atomic<bool>* flag() const;
  // The first signal received, or 0.
  int signal() const;
};

// 128 + the signal that stopped the command (InterruptScope::signal() != 0).
int InterruptedExitStatus(int signal);

// "SIGINT", "SIGTERM", "SIGHUP" or "signal N", for messages.
const char* SignalName(int signal);

}  // namespace mgso::app
