#include "mgso/eval/render_evaluation.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/image/image_io.h"
#include "mgso/io/open_dataset.h"
#include "mgso/splat/initialization.h"
#include "mgso/splat/splat_ply.h"
#include "mgso/testing/temp_dir.h"
#include "mgso/util/error.h"

namespace mgso::eval {
namespace {

// A wall of coloured Gaussians 3 m in front of cameras moving sideways.
splat::Gaussians Wall() {
  std::vector<Vec3f> positions;
  std::vector<Vec3f> colors;
  for (int i = 0; i < 24; ++i) {
    for (int j = 0; j < 18; ++j) {
      positions.emplace_back(-1.2f + 0.1f * i, -0.9f + 0.1f * j, 3.0f);
      colors.emplace_back(0.5f + 0.4f * std::sin(0.7f * i), 0.5f + 0.4f * std::cos(0.5f * j),
                          (i + j) % 3 == 0 ? 0.9f : 0.2f);
    }
  }
  splat::InitializationOptions options;
  options.initial_opacity = 0.9f;
  return splat::GaussiansFromPoints(positions, colors, options);
}

SE3d PoseOf(int i) { return SE3d(SO3d(), Vec3d(0.02 * i, 0.0, 0.0)); }

// A DSO-folder dataset of `frames` images rendered from the map (so that a render at the same
// pose reproduces them exactly), at width × height with focal length f; frame i at
// exposure(i) when given.
std::filesystem::path WriteDataset(
    const testing::ScopedTempDir& dir, const splat::Gaussians& map, int frames, int width,
    int height, double f, const std::function<splat::ColourAffine(int)>& exposure = [](int) {
      return splat::ColourAffine{};
    }) {
  const std::filesystem::path root = dir.path() / "seq";
  char camera[256];
  std::snprintf(camera, sizeof(camera), "Pinhole %g %g %g %g 0\n%d %d\nnone\n%d %d\n", f, f,
                (width - 1) / 2.0, (height - 1) / 2.0, width, height, width, height);
  dir.WriteFile("seq/camera.txt", camera);
  splat::Renderer renderer;
  splat::View view;
  view.camera = {width, height, f, f, (width - 1) / 2.0, (height - 1) / 2.0};
  std::string times;
  for (int i = 0; i < frames; ++i) {
    view.cam_from_world = PoseOf(i).Inverse();
    char name[64];
    std::snprintf(name, sizeof(name), "images/%05d.png", i);
    std::filesystem::create_directories(root / "images");
    WriteImage(root / name, QuantizeRender(renderer.Render(map, view), exposure(i)));
    times += std::to_string(i) + " " + std::to_string(10.0 + i / 30.0) + "\n";
  }
  dir.WriteFile("seq/times.txt", times);
  return root;
}

SegmentedTrajectory Trajectory(int frames, int skip) {
  SegmentedTrajectory t;
  t.source = "traj.txt";
  t.segments.push_back({0, {}});
  for (int i = 0; i < frames; ++i) {
    if (i != skip) t.segments[0].poses.push_back({10.0 + i / 30.0, PoseOf(i)});
  }
  return t;
}

TEST(EvaluateRenders, RendersAtTheEstimatedPosesOfTheStride) {
  testing::ScopedTempDir dir;
  const splat::Gaussians map = Wall();
  const auto root = WriteDataset(dir, map, 7, 64, 48, 50.0);
  auto dataset = io::OpenDataset(root, {});
  RenderEvalOptions options;
  options.every = 2;  // frames 0, 2, 4, 6; frame 2 has no pose
  int calls = 0;
  const RenderEvaluation r = EvaluateRenders(
      *dataset, map, Trajectory(7, 2), options, nullptr,
      [&](const FrameQuality& q, const ImageRgb8& render, const ImageRgb8& reference) {
        ++calls;
        EXPECT_EQ(q.index % 2, 0);
        EXPECT_TRUE(render.SameSize(reference));
      });
  EXPECT_EQ(r.candidates, 4);
  EXPECT_EQ(r.without_pose, 1);
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(r.frames[1].index, 4);
  EXPECT_EQ(r.width, 64);
  EXPECT_EQ(r.num_gaussians, map.size());
  // The frames are renders of the map at these poses: identical images.
  EXPECT_DOUBLE_EQ(r.psnr, 100.0);
  EXPECT_NEAR(r.ssim, 1.0, 1e-12);
  EXPECT_FALSE(r.lpips.has_value());
  EXPECT_NE(r.lpips_note.find("no LPIPS weights"), std::string::npos);

  // A pose off by 5 cm is a worse render.
  SegmentedTrajectory shifted = Trajectory(7, -1);
  for (io::TimedPose& p : shifted.segments[0].poses) {
    p.world_from_cam = p.world_from_cam * SE3d(SO3d(), Vec3d(0.05, 0.0, 0.0));
  }
  const RenderEvaluation off = EvaluateRenders(*dataset, map, shifted, options, nullptr);
  EXPECT_EQ(off.frames.size(), 4u);
  EXPECT_LT(off.psnr, 35.0);
}

TEST(EvaluateRenders, RendersAreComparedAtTheirFramesExposure) {
  testing::ScopedTempDir dir;
  const splat::Gaussians map = Wall();
  const auto exposure = [](int i) { return splat::ColourAffine{0.5f + 0.2f * i, 0.02f}; };
  auto dataset = io::OpenDataset(WriteDataset(dir, map, 4, 64, 48, 50.0, exposure), {});
  RenderEvalOptions options;
  options.every = 1;
  const SegmentedTrajectory poses = Trajectory(4, -1);
  std::vector<FrameExposure> exposures;
  for (int i = 0; i < 4; ++i)
    exposures.push_back({poses.segments[0].poses[i].timestamp, exposure(i)});
  const RenderEvaluation as_rendered = EvaluateRenders(*dataset, map, poses, options, nullptr);
  EXPECT_LT(as_rendered.psnr, 25.0);
  const RenderEvaluation exposed =
      EvaluateRenders(*dataset, map, poses, options, nullptr, {}, &exposures);
  EXPECT_DOUBLE_EQ(exposed.psnr, 100.0);  // the frames are the renders at these exposures
  // A frame without an exposure within the tolerance is compared as rendered.
  exposures.erase(exposures.begin() + 1);
  const RenderEvaluation partial =
      EvaluateRenders(*dataset, map, poses, options, nullptr, {}, &exposures);
  EXPECT_DOUBLE_EQ(partial.frames[0].psnr, 100.0);
  EXPECT_LT(partial.frames[1].psnr, 30.0);
}

TEST(EvaluateRenders, ScaleRendersAtTheMapsResolution) {
  testing::ScopedTempDir dir;
  const splat::Gaussians map = Wall();
  const auto root = WriteDataset(dir, map, 3, 128, 96, 100.0);
  auto dataset = io::OpenDataset(root, {});
  RenderEvalOptions options;
  options.every = 1;
  options.scale = 0.5;
  const RenderEvaluation r = EvaluateRenders(*dataset, map, Trajectory(3, -1), options, nullptr);
  EXPECT_EQ(r.width, 64);
  EXPECT_EQ(r.height, 48);
  ASSERT_EQ(r.frames.size(), 3u);
  // The half-resolution render against the 2×2 means of the full one: close, not identical.
  EXPECT_GT(r.psnr, 28.0);
  EXPECT_LT(r.psnr, 100.0);
}

TEST(EvaluateRenders, NoMatchingPoseIsAnErrorNamingTheTrajectory) {
  testing::ScopedTempDir dir;
  const splat::Gaussians map = Wall();
  auto dataset = io::OpenDataset(WriteDataset(dir, map, 2, 32, 24, 25.0), {});
  SegmentedTrajectory t = Trajectory(2, -1);
  for (io::TimedPose& p : t.segments[0].poses) p.timestamp += 100.0;
  try {
    EvaluateRenders(*dataset, map, t, RenderEvalOptions{}, nullptr);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("traj.txt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("estimated pose"), std::string::npos) << e.what();
  }
  RenderEvalOptions bad;
  bad.scale = 0.3;
  EXPECT_THROW(bad.Validate(), InputError);
}

TEST(BoxDownscale, MeansAndCamera) {
  ImageRgb8 image(4, 2);
  for (int x = 0; x < 4; ++x) image(x, 0, 0) = image(x, 1, 0) = static_cast<std::uint8_t>(10 * x);
  const ImageRgb8 half = BoxDownscale(image, 2);
  EXPECT_EQ(half.width(), 2);
  EXPECT_EQ(half(0, 0, 0), 5);   // (0 + 10 + 0 + 10) / 4
  EXPECT_EQ(half(1, 0, 0), 25);  // (20 + 30 + 20 + 30) / 4
  const PinholeCamera c = BoxDownscaleCamera({640, 480, 500, 500, 319.5, 239.5}, 2);
  EXPECT_EQ(c.width, 320);
  EXPECT_DOUBLE_EQ(c.fx, 250.0);
  EXPECT_DOUBLE_EQ(c.cx, 159.5);  // (319.5 + 0.5) / 2 − 0.5: the image centre stays the centre
}

TEST(ReadMapSize, BytesAndGaussiansFromTheHeader) {
  testing::ScopedTempDir dir;
  const splat::Gaussians map = Wall();
  splat::WriteSplatPly(dir.path() / "map.ply", map);
  const MapSize size = ReadMapSize(dir.path() / "map.ply");
  EXPECT_EQ(size.gaussians, map.size());
  EXPECT_EQ(size.bytes, splat::SplatPlyFileSize(map));
  EXPECT_DOUBLE_EQ(size.megabytes(), static_cast<double>(size.bytes) / 1e6);
  EXPECT_THROW(ReadMapSize(dir.path() / "none.ply"), InputError);
  const auto junk = dir.WriteFile("junk.ply", "hello\nworld\n");
  EXPECT_THROW(ReadMapSize(junk), InputError);
}

}  // namespace
}  // namespace mgso::eval
