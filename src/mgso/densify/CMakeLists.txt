# The MGSO point cloud (the paper's SLAM module): extra points traced off the tracking path
# and Delaunay interpolation of low-gradient regions, joined to the odometry's keyframes.
mgso_add_library(NAME densify
  SRCS delaunay_fill.cc extra_points.cc keyframe_densifier.cc
  DEPS mgso::util mgso::image mgso::camera mgso::odometry
  PRIVATE_DEPS opencv_core opencv_imgproc CGAL::CGAL)

mgso_add_test(NAME densify
  SRCS delaunay_fill_test.cc extra_points_test.cc
  DEPS mgso::densify mgso::odometry mgso::synth)
