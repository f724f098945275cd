mgso_add_library(NAME geometry SRCS umeyama.cc DEPS Eigen3::Eigen)
mgso_add_test(NAME geometry
              SRCS so3_test.cc se3_test.cc sim3_test.cc umeyama_test.cc quaternion_test.cc
              DEPS mgso::geometry)
