#include "mgso/util/thread_priority.h"

#include <thread>

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

namespace mgso {
namespace {

TEST(ThreadPriority, KnowsItsNames) {
  for (const char* name : {"normal", "nice10", "nice19", "idle"}) {
    EXPECT_TRUE(IsThreadPriority(name)) << name;
  }
  EXPECT_FALSE(IsThreadPriority("realtime"));
  EXPECT_FALSE(IsThreadPriority(""));
}

// Each class applies to the calling thread alone (Linux: per-thread nice, SCHED_IDLE).
TEST(ThreadPriority, AppliesToTheCallingThreadOnly) {
  const int own_nice = getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()));
  int nice_there = 0;
  int policy_there = -1;
  std::thread([&] {
    ASSERT_TRUE(SetThisThreadsPriority("nice19"));
    nice_there = getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()));
  }).join();
  EXPECT_EQ(nice_there, 19);
  std::thread([&] {
    ASSERT_TRUE(SetThisThreadsPriority("idle"));
    policy_there = sched_getscheduler(0);
  }).join();
  EXPECT_EQ(policy_there, SCHED_IDLE);
  EXPECT_EQ(getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid())), own_nice);
  EXPECT_NE(sched_getscheduler(0), SCHED_IDLE);
}

}  // namespace
}  // namespace mgso
