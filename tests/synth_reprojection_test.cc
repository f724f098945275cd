// `mgso synth` output re-projects correctly through the readers: for random pixels of one
// frame, back-projecting with the ground-truth depth, moving by the ground-truth poses and
// projecting into another frame lands on matching colour. Checked for every layout the
// generator writes (so every reader path is exercised end to end), and checked to fail
// when the relative pose is inverted or transposed.

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "mgso/camera/undistorter.h"
#include "mgso/image/bilinear.h"
#include "mgso/io/open_dataset.h"
#include "mgso/testing/temp_dir.h"

#include "tests/run_command.h"

namespace mgso::testing {
namespace {

struct WarpStats {
  int compared = 0;
  double median_abs_diff = 0.0;  // mean over RGB, in 8-bit levels
};

// Warps pixels of frame a into frame b with the given b_from_a; compares colours where the
// point is visible in b (its depth agrees with b's depth map).
WarpStats WarpAndCompare(const io::Frame& a, const ImageF& depth_a, const io::Frame& b,
                         const ImageF& depth_b, const PinholeCamera& camera, const SE3d& b_from_a) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> ux(2, camera.width - 3);
  std::uniform_int_distribution<int> uy(2, camera.height - 3);
  std::vector<double> diffs;
  for (int trial = 0; trial < 4000; ++trial) {
    const int x = ux(rng);
    const int y = uy(rng);
    const float z = depth_a(x, y);
    if (!(z > 0.1f)) continue;
    const Vec3d p_a = camera.Unproject(Vec2d(x, y), z);
    const Vec3d p_b = b_from_a * p_a;
    if (p_b.z() < 0.1) continue;
    const Vec2d uv = camera.Project(p_b);
    if (!InsideForBilinear(static_cast<float>(uv.x()), static_cast<float>(uv.y()), camera.width,
                           camera.height)) {
      continue;
    }
    const double zb =
        SampleBilinear(depth_b, static_cast<float>(uv.x()), static_cast<float>(uv.y()));
    if (std::abs(zb - p_b.z()) > 0.02 * p_b.z()) continue;  // occluded or on an edge
    float rgb_b[3];
    SampleBilinear(b.rgb, static_cast<float>(uv.x()), static_cast<float>(uv.y()), rgb_b);
    double diff = 0;
    for (int c = 0; c < 3; ++c) diff += std::abs(double{rgb_b[c]} - a.rgb(x, y, c)) / 3.0;
    diffs.push_back(diff);
  }
  WarpStats stats;
  stats.compared = static_cast<int>(diffs.size());
  if (!diffs.empty()) {
    std::nth_element(diffs.begin(), diffs.begin() + diffs.size() / 2, diffs.end());
    stats.median_abs_diff = diffs[diffs.size() / 2];
  }
  return stats;
}

class SynthReprojection : public ::testing::TestWithParam<std::string> {};

TEST_P(SynthReprojection, GroundTruthWarpMatchesColour) {
  const std::string format = GetParam();
  ScopedTempDir dir;
  const auto out = dir.path() / format;
  const auto result = RunMgso({"synth", out.string(), "--frames", "12", "--width", "160",
                               "--height", "120", "--format", format, "--seed", "3"});
  ASSERT_EQ(result.exit_code, 0) << result.output;

  auto dataset = io::OpenDataset(out, io::DatasetOptions{});
  ASSERT_EQ(dataset->info().format, format);
  ASSERT_EQ(dataset->size(), 12);
  const Undistorter undistorter(dataset->info().calibration.input,
                                dataset->info().calibration.output);
  ASSERT_TRUE(undistorter.is_identity());  // synthetic cameras are exact pinholes
  const PinholeCamera& camera = undistorter.output();

  const io::Frame a = dataset->ReadFrame(0);
  const io::Frame b = dataset->ReadFrame(6);  // mid-loop: the trajectory closes on itself
  const auto depth_a = dataset->ReadDepth(0);
  const auto depth_b = dataset->ReadDepth(6);
  ASSERT_TRUE(a.world_from_cam && b.world_from_cam && depth_a && depth_b);
  const SE3d b_from_a = b.world_from_cam->Inverse() * *a.world_from_cam;
  // The frames must have moved enough for the test to mean something.
  ASSERT_GT(b_from_a.translation().norm() + b_from_a.rotation().Log().norm(), 0.03);

  const WarpStats right = WarpAndCompare(a, *depth_a, b, *depth_b, camera, b_from_a);
  EXPECT_GT(right.compared, 1000);
  // JPEG (Replica layout) adds a little error.
  EXPECT_LT(right.median_abs_diff, format == "replica" ? 4.0 : 2.0) << format;

  // The same check with a wrong pose must fail clearly.
  const WarpStats inverted = WarpAndCompare(a, *depth_a, b, *depth_b, camera, b_from_a.Inverse());
  SE3d transposed = b_from_a;
  transposed.set_rotation(b_from_a.rotation().Inverse());
  const WarpStats wrong_rotation = WarpAndCompare(a, *depth_a, b, *depth_b, camera, transposed);
  for (const WarpStats& wrong : {inverted, wrong_rotation}) {
    EXPECT_TRUE(wrong.compared < right.compared / 2 ||
                wrong.median_abs_diff > 3 * right.median_abs_diff + 3.0)
        << format << ": wrong pose still matches (" << wrong.compared << " pixels, median "
        << wrong.median_abs_diff << ")";
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, SynthReprojection, ::testing::Values("tum", "dso", "replica"));

}  // namespace
}  // namespace mgso::testing
