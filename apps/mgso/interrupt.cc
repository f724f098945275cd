#include "apps/mgso/interrupt.h"

#include <csignal>
#include <cstdio>
#include <ctime>

#include <unistd.h>

#include "mgso/util/error.h"

namespace mgso::app {
namespace {

// The process-wide state of the handlers (a signal handler can reach nothing else): the
// flag the command polls and the first signal's number. Lock-free atomics only.
std::atomic<bool> g_interrupted{false};
std::atomic<int> g_signal{0};
std::atomic<bool> g_installed{false};

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
struct sigaction g_previous[3];

// A repeat within this long of the first is the same request: `timeout` signals both the
// command and its process group, so the command gets two at once.
constexpr long long kRepeatWindowNs = 100'000'000;
std::atomic<long long> g_first_ns{0};

long long MonotonicNs() {  // clock_gettime is async-signal-safe
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<long long>(t.tv_sec) * 1'000'000'000LL + t.tv_nsec;
}

extern "C" void OnStopSignal(int signal) {
  int none = 0;
  if (g_signal.compare_exchange_strong(none, signal)) {
    g_first_ns.store(MonotonicNs());
    g_interrupted.store(true);
    return;
  }
  // A second request: stop now (only async-signal-safe calls here).
  if (MonotonicNs() - g_first_ns.load() >= kRepeatWindowNs) {
    ::_exit(InterruptedExitStatus(g_signal.load()));
  }
}

}  // namespace

InterruptScope::InterruptScope() {
  MGSO_CHECK(!g_installed.exchange(true), "nested InterruptScope");
  g_interrupted.store(false);
  g_signal.store(0);
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  for (int k = 0; k < 3; ++k) ::sigaction(kSignals[k], &action, &g_previous[k]);
}

InterruptScope::~InterruptScope() {
  for (int k = 0; k < 3; ++k) ::sigaction(kSignals[k], &g_previous[k], nullptr);
  g_installed.store(false);
}

const std::atomic<bool>* InterruptScope::flag() const { return &g_interrupted; }

int InterruptScope::signal() const { return g_signal.load(); }

int InterruptedExitStatus(int signal) { return 128 + signal; }

const char* SignalName(int signal) {
  switch (signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "a signal";
  }
}

}  // namespace mgso::app
