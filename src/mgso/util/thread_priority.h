#pragma once
// Scheduling classes for the system's helper threads (Linux; best effort: without the
// permission nothing changes). Each applies to the calling thread alone.
//   normal  unchanged
//   nice10  per-thread nice 10
//   nice19  per-thread nice 19
//   idle    SCHED_IDLE: runs only on CPU time no other thread of the machine wants

#include <string_view>

namespace mgso {

bool IsThreadPriority(std::string_view name);
// Returns false when the class could not be set (it is then logged at debug level).
bool SetThisThreadsPriority(std::string_view name);

}  // namespace mgso
