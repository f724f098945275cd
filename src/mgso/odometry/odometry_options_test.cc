#include "mgso/odometry/odometry_options.h"

#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/util/error.h"

namespace mgso::odometry {
namespace {

// Each error names the option by the path a user types in config.yaml or --set, also for
// the selector options that appear twice (the window's selection, the initializer's own).
TEST(OdometryOptions, ErrorsNameTheOptionByItsPathInTheConfiguration) {
  const std::vector<std::pair<std::string, std::function<void(OdometryOptions&)>>> cases = {
      {"odometry.point_density", [](OdometryOptions& o) { o.point_density = 1; }},
      {"odometry.window.max_iterations", [](OdometryOptions& o) { o.window.max_iterations = -1; }},
      {"odometry.initializer.max_rmse", [](OdometryOptions& o) { o.initializer.max_rmse = -1; }},
      {"odometry.initializer.selector.block_size",
       [](OdometryOptions& o) { o.initializer.selector.block_size = 0; }},
      {"odometry.selection.block_size", [](OdometryOptions& o) { o.selection.block_size = 0; }},
      {"odometry.tracker.huber", [](OdometryOptions& o) { o.tracker.huber = -1; }},
      {"odometry.trace.step_size", [](OdometryOptions& o) { o.trace.step_size = 0; }},
  };
  for (const auto& [path, spoil] : cases) {
    OdometryOptions options;
    spoil(options);
    try {
      options.Validate();
      ADD_FAILURE() << path << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), "option " + path) << e.what();
    }
  }
}

}  // namespace
}  // namespace mgso::odometry
