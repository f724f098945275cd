// End to end: odometry-like events from a synthetic room sequence (exact poses, depth and
// images at 160×120), seeded and trained by the mapper.

#include <cstdio>
#include <deque>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/mapping/mapper.h"
#include "mgso/splat/image_loss.h"
#include "mgso/testing/mapping_test_util.h"

namespace mgso::mapping {
namespace {

using testing::GridPoints;
using testing::KeyframeEventOf;
using testing::MakeSyntheticSequence;
using testing::SyntheticSequence;

constexpr int kKeyframes = 10;
constexpr int kFrameStep = 12;
constexpr int kWindow = 4;
constexpr int kPointStride = 3;

// The event stream of a DSO-like odometry over the sequence: a new keyframe hosts a few
// points, the window update after it carries the window's keyframes with all their points,
// and a keyframe leaving the window gets its final event. `between` runs after each
// keyframe's events (training, in the mapping thread's place).
template <class Between>
void Replay(const SyntheticSequence& sequence, Mapper& mapper, Between&& between) {
  mapper.Handle(odometry::SegmentStartEvent{0, 0});
  std::deque<int> window;
  std::vector<std::vector<odometry::KeyframePoint>> points;
  for (int k = 0; k < static_cast<int>(sequence.keyframes.size()); ++k) {
    const testing::SyntheticKeyframe& keyframe = sequence.keyframes[static_cast<std::size_t>(k)];
    points.push_back(GridPoints(keyframe, kPointStride, k % kPointStride));
    const auto& all = points.back();
    mapper.Handle(KeyframeEventOf(keyframe, k, 0, {all.begin(), all.begin() + 20}));
    window.push_back(k);
    odometry::WindowUpdateEvent update;
    for (const int w : window) {
      update.keyframes.push_back({w,
                                  sequence.keyframes[static_cast<std::size_t>(w)].world_from_cam,
                                  points[static_cast<std::size_t>(w)],
                                  {}});
    }
    mapper.Handle(update);
    if (static_cast<int>(window.size()) > kWindow) {
      const int leaving = window.front();
      window.pop_front();
      mapper.Handle(odometry::KeyframeFinalEvent{
          leaving,
          0,
          sequence.keyframes[static_cast<std::size_t>(leaving)].world_from_cam,
          points[static_cast<std::size_t>(leaving)],
          -1,
          {}});
    }
    between();
  }
  for (const int w : window) {
    mapper.Handle(
        odometry::KeyframeFinalEvent{w,
                                     0,
                                     sequence.keyframes[static_cast<std::size_t>(w)].world_from_cam,
                                     points[static_cast<std::size_t>(w)],
                                     -1,
                                     {}});
  }
}

std::vector<float> ToFloat(const ImageRgb8& image) {
  std::vector<float> out(image.num_values());
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = image.data()[k] / 255.0f;
  return out;
}

// Mean PSNR of the map rendered at every keyframe against its image.
double KeyframePsnr(Mapper& mapper, const SyntheticSequence& sequence) {
  double sum = 0.0;
  for (const testing::SyntheticKeyframe& keyframe : sequence.keyframes) {
    const std::vector<float> render = ToFloat(mapper.Render(0, keyframe.world_from_cam));
    const std::vector<float> truth = ToFloat(*keyframe.rgb);
    sum += splat::Psnr(render.data(), truth.data(), static_cast<int>(truth.size()));
  }
  return sum / static_cast<double>(sequence.keyframes.size());
}

class MapperSynthetic : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sequence_ = new SyntheticSequence(MakeSyntheticSequence(kKeyframes, kFrameStep));
  }
  static void TearDownTestSuite() {
    delete sequence_;
    sequence_ = nullptr;
  }
  static MapperOptions Options() {
    MapperOptions options;
    options.trainer.densification.interval = 200;  // a few densifications within the test
    return options;
  }
  static SyntheticSequence* sequence_;
};
SyntheticSequence* MapperSynthetic::sequence_ = nullptr;

TEST_F(MapperSynthetic, TrainingRaisesKeyframePsnrFarAboveTheSeededMap) {
  Mapper seeded_only(Options(), sequence_->camera);
  Replay(*sequence_, seeded_only, [] {});
  const double seeded_psnr = KeyframePsnr(seeded_only, *sequence_);
  const MapperStats seeded_stats = seeded_only.stats();

  Mapper mapper(Options(), sequence_->camera);
  Replay(*sequence_, mapper, [&] {
    for (int i = 0; i < 40; ++i) ASSERT_TRUE(mapper.TrainStep());
  });
  while (mapper.iterations() < 800) ASSERT_TRUE(mapper.TrainStep());
  const double trained_psnr = KeyframePsnr(mapper, *sequence_);
  const MapperStats stats = mapper.stats();

  std::printf(
      "  seeded: %lld Gaussians (%lld considered, %lld covered, %d passes, %.2f ms/pass), "
      "PSNR %.2f dB\n",
      seeded_stats.gaussians_seeded, seeded_stats.points_considered, seeded_stats.points_covered,
      seeded_stats.seeding_passes, seeded_stats.seeding_ms / seeded_stats.seeding_passes,
      seeded_psnr);
  // One count per pyramid level (two with the default [8] schedule: ASan caught a third
  // read past the end).
  std::string levels;
  for (const int n : stats.iterations_per_level) {
    levels += (levels.empty() ? "" : "/") + std::to_string(n);
  }
  std::printf(
      "  trained: %d iterations (levels %s), %d Gaussians (%lld seeded, %lld cloned, "
      "%lld split, %lld pruned), PSNR %.2f dB\n",
      stats.iterations, levels.c_str(), stats.output_gaussians, stats.gaussians_seeded,
      stats.cloned, stats.split, stats.pruned, trained_psnr);

  EXPECT_EQ(stats.keyframes, kKeyframes);
  // Each keyframe's grid sees mostly the same room: the alpha test must keep the map far
  // smaller than all the points (10 keyframes × ~2000).
  EXPECT_LT(seeded_stats.gaussians_seeded, seeded_stats.points_considered / 2);
  EXPECT_GT(trained_psnr, seeded_psnr + 6.0);
  EXPECT_GT(trained_psnr, 25.0);
}

}  // namespace
}  // namespace mgso::mapping
