# Evaluation: trajectory metrics (ATE), image metrics and reports.
mgso_add_library(NAME eval
  SRCS trajectory_metrics.cc
  DEPS mgso::util mgso::geometry mgso::io)

mgso_add_test(NAME eval
  SRCS trajectory_metrics_test.cc
  DEPS mgso::eval)
