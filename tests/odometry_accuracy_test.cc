// The odometry's accuracy on 300-frame synthetic sequences of both scenes (640×480, 30 fps)
// and on a variant with exposure changes: after Sim3 alignment the ATE is below 0.2 % of the
// path length, with no tracking loss. Also: deterministic runs repeat bit for bit, and a
// scene cut starts a new segment instead of ending the run.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mgso/synth/synthetic_dataset.h"
#include "mgso/system/odometry_run.h"

namespace mgso {
namespace {

synth::SynthOptions Sequence(const std::string& scene, int frames = 300) {
  synth::SynthOptions options;
  options.scene = scene;
  options.frames = frames;
  return options;
}

struct Accuracy {
  double ate_percent = 0.0;
  double ate_m = 0.0;
  system::OdometryRunResult run;
};

Accuracy RunOn(io::Dataset& dataset, bool deterministic) {
  system::SystemConfig config;
  Accuracy accuracy;
  accuracy.run = system::RunOdometry(dataset, config, deterministic, nullptr);
  nlohmann::json metrics;
  system::AddTrajectoryMetrics(accuracy.run.trajectory, dataset.ground_truth(), 0.01, &metrics);
  accuracy.ate_percent = metrics.value("ate_percent_of_path", 100.0);
  accuracy.ate_m = metrics.value("ate_rmse_m", 1.0);
  return accuracy;
}

void ExpectAccurate(const Accuracy& a, const std::string& name) {
  EXPECT_EQ(a.run.stats.segments, 1) << name << ": tracking was lost";
  EXPECT_EQ(a.run.stats.lost, 0) << name;
  // All frames but the initializer's are tracked.
  EXPECT_GE(a.run.stats.tracked_frames, 280) << name;
  EXPECT_LT(a.ate_percent, 0.2) << name << ": ATE " << a.ate_m << " m";
  ::testing::Test::RecordProperty(name + "_ate_percent", std::to_string(a.ate_percent));
  std::printf("%s: ATE %.5f m = %.4f %% of the path, %d keyframes\n", name.c_str(), a.ate_m,
              a.ate_percent, a.run.stats.keyframes);
}

TEST(OdometryAccuracy, RoomScene) {
  synth::SyntheticDataset dataset(Sequence("room"), synth::RenderCacheFromEnvironment());
  ExpectAccurate(RunOn(dataset, /*deterministic=*/false), "room");
}

TEST(OdometryAccuracy, OfficeScene) {
  synth::SyntheticDataset dataset(Sequence("office"), synth::RenderCacheFromEnvironment());
  ExpectAccurate(RunOn(dataset, /*deterministic=*/false), "office");
}

TEST(OdometryAccuracy, RoomWithExposureChanges) {
  synth::SynthOptions options = Sequence("room");
  options.photometric.exposure_changes = true;
  synth::SyntheticDataset dataset(options, synth::RenderCacheFromEnvironment());
  ExpectAccurate(RunOn(dataset, /*deterministic=*/false), "room_exposure");
}

TEST(OdometryAccuracy, DeterministicRunsRepeatBitForBit) {
  synth::SyntheticDataset dataset(Sequence("room", 60), synth::RenderCacheFromEnvironment());
  const Accuracy a = RunOn(dataset, true);
  const Accuracy b = RunOn(dataset, true);
  ASSERT_EQ(a.run.trajectory.size(), b.run.trajectory.size());
  for (std::size_t i = 0; i < a.run.trajectory.size(); ++i) {
    EXPECT_EQ(a.run.trajectory[i].world_from_cam.matrix(),
              b.run.trajectory[i].world_from_cam.matrix())
        << "frame " << a.run.trajectory[i].frame_id;
  }
  ASSERT_EQ(a.run.points.size(), b.run.points.size());
  for (std::size_t i = 0; i < a.run.points.size(); ++i) {
    EXPECT_EQ(a.run.points[i].position, b.run.points[i].position);
  }
  EXPECT_EQ(a.ate_m, b.ate_m);
}

// A dataset that cuts from one sequence to another mid-way.
class SceneCutDataset : public io::Dataset {
 public:
  SceneCutDataset(const synth::SynthOptions& a, const synth::SynthOptions& b, int cut)
      : first_(a, synth::RenderCacheFromEnvironment()),
        second_(b, synth::RenderCacheFromEnvironment()),
        cut_(cut) {
    info_ = first_.info();
    for (int i = 0; i < size().value(); ++i) {
      const auto& gt = i < cut_ ? first_.ground_truth()[i] : second_.ground_truth()[i - cut_];
      // Timestamps continue; the second part's ground truth is in its own world.
      ground_truth_.push_back({Timestamp(i), gt.world_from_cam});
    }
  }
  const io::SequenceInfo& info() const override { return info_; }
  std::optional<int> size() const override { return cut_ + second_.size().value(); }
  io::Frame ReadFrame(int index) override {
    io::Frame frame = index < cut_ ? first_.ReadFrame(index) : second_.ReadFrame(index - cut_);
    frame.index = index;
    frame.timestamp = Timestamp(index);
    return frame;
  }
  const std::vector<io::TimedPose>& ground_truth() const override { return ground_truth_; }

 private:
  static double Timestamp(int index) { return 1.0 + index / 30.0; }
  synth::SyntheticDataset first_;
  synth::SyntheticDataset second_;
  int cut_;
  io::SequenceInfo info_;
  std::vector<io::TimedPose> ground_truth_;
};

TEST(OdometryAccuracy, SceneCutStartsANewSegment) {
  SceneCutDataset dataset(Sequence("room", 60), Sequence("office", 60), 60);
  const Accuracy a = RunOn(dataset, true);
  EXPECT_EQ(a.run.stats.segments, 2);
  EXPECT_EQ(a.run.stats.lost, 1);
  // Both parts are tracked after (re)initialization, each in its own segment.
  int first = 0;
  int second = 0;
  for (const auto& e : a.run.trajectory) {
    (e.segment == 0 ? first : second) += 1;
    EXPECT_EQ(e.segment, e.frame_id < 60 ? 0 : 1) << "frame " << e.frame_id;
  }
  EXPECT_GT(first, 45);
  EXPECT_GT(second, 40);
  const std::string text = system::FormatSegmentedTrajectory(a.run.trajectory);
  EXPECT_NE(text.find("# segment 1"), std::string::npos);
  // Each segment is accurate in its own frame and scale (aligned separately).
  EXPECT_LT(a.ate_percent, 0.5);
}

}  // namespace
}  // namespace mgso
