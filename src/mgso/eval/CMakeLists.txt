# Evaluation: trajectory metrics (ATE, RPE), image metrics (PSNR, SSIM, LPIPS), the render
# protocol, the MGSO point cloud's depth accuracy and coverage, plots and reports.
mgso_add_library(NAME eval
  SRCS trajectory_metrics.cc trajectory_evaluation.cc
       image_metrics.cc lpips_weights.cc lpips.cc
       render_evaluation.cc frame_exposure.cc plots.cc report.cc point_cloud_quality.cc
  DEPS mgso::util mgso::geometry mgso::image mgso::camera mgso::io mgso::odometry mgso::splat
       nlohmann_json::nlohmann_json
  PRIVATE_DEPS opencv_core opencv_imgproc)

mgso_add_test(NAME eval
  SRCS trajectory_metrics_test.cc trajectory_evaluation_test.cc image_metrics_test.cc lpips_test.cc render_evaluation_test.cc
       frame_exposure_test.cc
  DEPS mgso::eval)
