mgso_add_library(NAME image
  SRCS convert.cc gradient.cc image_io.cc pyramid.cc
  DEPS mgso::util
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs)

mgso_add_test(NAME image
  SRCS bilinear_test.cc convert_test.cc gradient_test.cc image_io_test.cc image_test.cc
       pyramid_test.cc
  DEPS mgso::image opencv_core opencv_imgcodecs)
