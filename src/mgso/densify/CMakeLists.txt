# Densification of keyframe point clouds: Delaunay interpolation of low-gradient regions
# (the MGSO paper's SLAM module).
mgso_add_library(NAME densify
  SRCS delaunay_fill.cc
  DEPS mgso::util mgso::image mgso::camera
  PRIVATE_DEPS opencv_core opencv_imgproc CGAL::CGAL)

mgso_add_test(NAME densify
  SRCS delaunay_fill_test.cc
  DEPS mgso::densify mgso::odometry mgso::synth)
