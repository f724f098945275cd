#include "mgso/util/thread_priority.h"

#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <unistd.h>

namespace mgso {

bool IsThreadPriority(std::string_view name) {
  return name == "normal" || name == "nice10" || name == "nice19" || name == "idle";
}

bool SetThisThreadsPriority(std::string_view name) {
  if (name == "normal") return true;
  if (name == "idle") {
    sched_param param{};
    param.sched_priority = 0;
    if (sched_setscheduler(0, SCHED_IDLE, &param) == 0) return true;
    spdlog::debug("could not put a thread in SCHED_IDLE");
    return false;
  }
  const int nice_value = name == "nice19" ? 19 : 10;
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), nice_value) == 0) return true;
  spdlog::debug("could not lower a thread's priority to nice {}", nice_value);
  return false;
}

}  // namespace mgso
