// The MGSO point cloud on the synthetic sequences (640×480), against ground-truth depth:
// - the office (the low-texture scene) with points.mode = full covers at least 90 % of the
//   16×16 cells of a keyframe, and its interpolated points on planar regions are within 2 %
//   (median) of the true depth; extra points add several times the tracked points, at a
//   depth error comparable to theirs;
// - the extra and interpolated points never enter the pose estimation: the trajectory is the
//   same bit for bit in every mode (deterministic runs);
// - keep_fraction halves the cloud.
// docs/densify.md has the full table (build/bin/mgso_point_cloud_bench).

#include "mgso/eval/point_cloud_quality.h"

#include <cstdio>

#include <gtest/gtest.h>

#include "mgso/odometry/front_end/frame_preparer.h"
#include "mgso/synth/synthetic_dataset.h"
#include "mgso/system/odometry_run.h"

namespace mgso {
namespace {

using Source = odometry::KeyframePoint::Source;

struct ModeRun {
  system::OdometryRunResult run;
  eval::PointCloudQuality quality;
};

ModeRun RunMode(const std::string& scene, int frames, const std::string& mode,
                double keep_fraction = 1.0) {
  synth::SynthOptions options;
  options.scene = scene;
  options.frames = frames;
  synth::SyntheticDataset dataset(options, synth::RenderCacheFromEnvironment());
  system::SystemConfig config;
  config.points.mode = mode;
  config.points.keep_fraction = keep_fraction;
  eval::PointCloudQualityAccumulator accumulator(odometry::FramePreparer(dataset.info()).camera());
  ModeRun r;
  r.run = system::RunOdometry(dataset, config, /*deterministic=*/true, nullptr,
                              [&](const odometry::KeyframeFinalEvent& event) {
                                accumulator.Add(event, *dataset.ReadDepth(event.frame_id));
                              });
  r.quality = accumulator.Result();
  std::printf("%s\n", eval::FormatPointCloudQuality({{scene + " " + mode, r.quality}}).c_str());
  return r;
}

const eval::SourceQuality& Of(const ModeRun& r, Source source) {
  return r.quality.sources[static_cast<int>(source)];
}

TEST(PointCloudQuality, OfficeFullCoversTheImageWithAccurateInterpolation) {
  const ModeRun full = RunMode("office", 300, "full");
  ASSERT_GT(full.quality.keyframes, 20);
  EXPECT_GE(full.quality.coverage, 0.90);
  const eval::SourceQuality& interpolated = Of(full, Source::kInterpolated);
  ASSERT_GT(interpolated.planar_evaluated, 10000);
  EXPECT_LT(interpolated.planar_median_error, 0.02);
  // Extra points: several times the tracked ones, about as accurate.
  const double tracked =
      Of(full, Source::kActive).per_keyframe + Of(full, Source::kMarginalized).per_keyframe;
  const eval::SourceQuality& extra = Of(full, Source::kExtra);
  EXPECT_GT(extra.per_keyframe, 3.0 * tracked);
  EXPECT_LT(extra.median_error, 0.01);
  EXPECT_LT(Of(full, Source::kMarginalized).median_error, 0.01);
}

TEST(PointCloudQuality, ModesShareTheTrajectoryAndKeepFractionHalves) {
  const ModeRun dso = RunMode("room", 60, "dso");
  const ModeRun extra = RunMode("room", 60, "extra");
  const ModeRun full = RunMode("room", 60, "full");
  const ModeRun halved = RunMode("room", 60, "dso", 0.5);
  for (const ModeRun* other : {&extra, &full, &halved}) {
    ASSERT_EQ(other->run.trajectory.size(), dso.run.trajectory.size());
    for (std::size_t i = 0; i < dso.run.trajectory.size(); ++i) {
      ASSERT_EQ(other->run.trajectory[i].world_from_cam.matrix(),
                dso.run.trajectory[i].world_from_cam.matrix())
          << "frame " << dso.run.trajectory[i].frame_id;
    }
  }
  EXPECT_EQ(Of(dso, Source::kExtra).points, 0);
  EXPECT_EQ(Of(dso, Source::kInterpolated).points, 0);
  EXPECT_GT(Of(extra, Source::kExtra).points, 0);
  EXPECT_EQ(Of(extra, Source::kInterpolated).points, 0);
  EXPECT_EQ(Of(full, Source::kExtra).points, Of(extra, Source::kExtra).points);
  EXPECT_GT(Of(full, Source::kInterpolated).points, 0);
  EXPECT_GT(full.quality.coverage, extra.quality.coverage);
  EXPECT_GT(extra.quality.coverage, dso.quality.coverage);
  const double ratio = halved.quality.points_per_keyframe / dso.quality.points_per_keyframe;
  EXPECT_NEAR(ratio, 0.5, 0.05);
  // The cloud written as points.ply holds the new sources, tagged.
  int sources[4] = {};
  for (const io::CloudPoint& p : full.run.points) ++sources[p.source];
  EXPECT_GT(sources[0], 0);
  EXPECT_EQ(sources[2], Of(full, Source::kExtra).points);
  EXPECT_EQ(sources[3], Of(full, Source::kInterpolated).points);
}

}  // namespace
}  // namespace mgso
