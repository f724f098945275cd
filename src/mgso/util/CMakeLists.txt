mgso_add_library(NAME util
  SRCS atomic_file.cc error.cc file_read.cc log.cc options.cc progress.cc thread_pool.cc thread_priority.cc
       timer.cc
  DEPS spdlog::spdlog Threads::Threads
  PRIVATE_DEPS TBB::tbb)

mgso_add_test(NAME util
  SRCS atomic_file_test.cc bounded_queue_test.cc error_test.cc file_read_test.cc options_test.cc order_statistic_test.cc progress_test.cc
       random_test.cc thread_pool_test.cc thread_priority_test.cc timer_test.cc
  DEPS mgso::util)
