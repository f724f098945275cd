# The DSO method: frame preparation, pixel selection, coarse tracking, keyframe policy.
mgso_add_library(NAME odometry
  SRCS affine_brightness.cc coarse_tracker.cc frame.cc frame_preparer.cc keyframe_policy.cc
       motion_hypotheses.cc pixel_selector.cc reference_depth.cc
  DEPS mgso::util mgso::geometry mgso::image mgso::camera mgso::io)

mgso_add_test(NAME odometry
  SRCS coarse_tracker_test.cc frame_test.cc keyframe_policy_test.cc motion_hypotheses_test.cc
       photometric_residual_test.cc
       pixel_selector_test.cc
  DEPS mgso::odometry mgso::synth)
