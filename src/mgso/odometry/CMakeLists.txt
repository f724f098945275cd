# The DSO method: frame preparation, pixel selection, coarse tracking, keyframe policy.
mgso_add_library(NAME odometry
  SRCS affine_brightness.cc coarse_tracker.cc frame.cc frame_preparer.cc initializer.cc
       keyframe_policy.cc motion_hypotheses.cc pixel_selector.cc reference_depth.cc window.cc
       window_accumulator.cc window_optimizer.cc window_residual.cc window_system.cc distance_map.cc immature_point.cc
       catch_up.cc frame_tracker.cc local_mapper.cc odometry.cc point_stage.cc odometry_events.cc odometry_options.cc
  DEPS mgso::util mgso::geometry mgso::image mgso::camera mgso::io nanoflann::nanoflann)

mgso_add_test(NAME odometry
  SRCS catch_up_test.cc coarse_tracker_test.cc frame_test.cc initializer_test.cc keyframe_policy_test.cc
       motion_hypotheses_test.cc
       photometric_residual_test.cc point_stage_test.cc
       pixel_selector_test.cc window_accumulator_test.cc window_optimizer_test.cc window_system_test.cc
       distance_map_test.cc immature_point_test.cc
  DEPS mgso::odometry mgso::synth)
