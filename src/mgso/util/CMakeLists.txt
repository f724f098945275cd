mgso_add_library(NAME util
  SRCS error.cc log.cc options.cc progress.cc thread_pool.cc thread_priority.cc timer.cc
  DEPS spdlog::spdlog Threads::Threads
  PRIVATE_DEPS TBB::tbb)

mgso_add_test(NAME util
  SRCS bounded_queue_test.cc error_test.cc options_test.cc order_statistic_test.cc progress_test.cc
       random_test.cc thread_pool_test.cc thread_priority_test.cc timer_test.cc
  DEPS mgso::util)
