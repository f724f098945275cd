mgso_add_library(NAME io
  SRCS config.cc point_cloud_ply.cc dataset_files.cc dso_dataset.cc euroc_dataset.cc euroc_files.cc
       image_folder_dataset.cc image_sequence_dataset.cc kitti_dataset.cc open_dataset.cc pose_association.cc
       replica_dataset.cc text_lines.cc trajectory.cc tum_dataset.cc video_dataset.cc
       zip_archive.cc
  DEPS mgso::util mgso::geometry mgso::image mgso::camera
  PRIVATE_DEPS yaml-cpp opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
# images.zip of DSO folders: optional, so that a build without libzip still reads folders.
if(LIBZIP_FOUND)
  target_link_libraries(mgso_io PRIVATE PkgConfig::LIBZIP)
  target_compile_definitions(mgso_io PRIVATE MGSO_HAVE_LIBZIP=1)
endif()

mgso_add_test(NAME io
  SRCS config_test.cc point_cloud_ply_test.cc dso_dataset_test.cc euroc_dataset_test.cc image_folder_dataset_test.cc kitti_dataset_test.cc open_dataset_test.cc trajectory_test.cc
       pose_association_test.cc replica_dataset_test.cc tum_dataset_test.cc
       video_dataset_test.cc
  DEPS mgso::io opencv_core opencv_videoio)
if(MGSO_BUILD_TESTS AND LIBZIP_FOUND)
  # The DSO test writes an images.zip with libzip.
  target_link_libraries(mgso_io_test PRIVATE PkgConfig::LIBZIP)
  target_compile_definitions(mgso_io_test PRIVATE MGSO_HAVE_LIBZIP=1)
endif()
