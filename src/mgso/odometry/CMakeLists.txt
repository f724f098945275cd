# The DSO method in its two halves (docs/odometry.md):
#   front_end/  what every frame needs, in the tracking thread: frame preparation, pixel
#               selection, coarse tracking against the latest reference, the keyframe
#               decision, the initializer (FrameTracker ties them together);
#   back_end/   what keyframes need, in the back-end thread: candidates and their epipolar
#               search, the window of keyframes and its photometric bundle adjustment with
#               marginalization, point activation, the densification's stage (WindowBackEnd
#               ties them together);
#   odometry.h  the Odometry facade that runs both (threaded or inline) and its options and
#               events; shared residual and brightness helpers beside it.
mgso_add_library(NAME odometry
  SRCS affine_brightness.cc odometry.cc odometry_events.cc odometry_options.cc
       front_end/coarse_tracker.cc front_end/frame.cc front_end/frame_preparer.cc
       front_end/frame_tracker.cc front_end/initializer.cc front_end/keyframe_policy.cc
       front_end/motion_hypotheses.cc front_end/pixel_selector.cc front_end/reference_depth.cc
       back_end/catch_up.cc back_end/distance_map.cc back_end/immature_point.cc
       back_end/point_stage.cc back_end/window.cc back_end/window_accumulator.cc
       back_end/window_back_end.cc back_end/window_optimizer.cc back_end/window_residual.cc
       back_end/window_system.cc
  DEPS mgso::util mgso::geometry mgso::image mgso::camera mgso::io nanoflann::nanoflann)

mgso_add_test(NAME odometry
  SRCS odometry_options_test.cc photometric_residual_test.cc pixel_jacobian_test.cc
       front_end/coarse_tracker_test.cc front_end/frame_test.cc front_end/initializer_test.cc
       front_end/keyframe_policy_test.cc front_end/motion_hypotheses_test.cc
       front_end/pixel_selector_test.cc
       back_end/catch_up_test.cc back_end/distance_map_test.cc back_end/immature_point_test.cc
       back_end/point_stage_test.cc back_end/window_accumulator_test.cc
       back_end/window_optimizer_test.cc back_end/window_system_test.cc
  DEPS mgso::odometry mgso::synth)
