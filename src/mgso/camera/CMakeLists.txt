# The undistorter's remap is its own bilinear loop and the vignette is read through
# mgso::image, so the library itself needs no OpenCV.
mgso_add_library(NAME camera
  SRCS camera_file.cc camera_limits.cc camera_models.cc photometric_calibration.cc pinhole_camera.cc
       undistorter.cc
  DEPS mgso::util mgso::image Eigen3::Eigen)

# The model tests cross-check RadTan and EquiDistant against OpenCV (calib3d).
mgso_add_test(NAME camera
  SRCS camera_models_test.cc camera_file_test.cc pinhole_camera_test.cc
       photometric_calibration_test.cc undistorter_test.cc
  DEPS mgso::camera opencv_core opencv_calib3d)
