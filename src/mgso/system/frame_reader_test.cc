#include "mgso/system/frame_reader.h"

#include <set>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/synth/synthetic_dataset.h"
#include "mgso/testing/synth_test_util.h"
#include "mgso/util/error.h"

namespace mgso::system {
namespace {

using std::chrono::duration;

// A small synthetic sequence served from memory; frames listed in `unreadable` fail to read
// as a damaged file would. Counts the reads.
class ReaderTestDataset : public io::Dataset {
 public:
  explicit ReaderTestDataset(int frames, std::set<int> unreadable = {})
      : source_(synth::testing::SmallSequence(frames, 64, 48), synth::RenderCacheFromEnvironment()),
        unreadable_(std::move(unreadable)) {
    for (int i = 0; i < frames; ++i) frames_.push_back(source_.ReadFrame(i));
  }
  const io::SequenceInfo& info() const override { return source_.info(); }
  std::optional<int> size() const override { return static_cast<int>(frames_.size()); }
  io::Frame ReadFrame(int index) override {
    ++reads_;
    if (unreadable_.contains(index)) throw InputError("frame_" + std::to_string(index), "damaged");
    return frames_.at(static_cast<std::size_t>(index));
  }
  const std::vector<io::TimedPose>& ground_truth() const override { return source_.ground_truth(); }
  int reads() const { return reads_; }

 private:
  synth::SyntheticDataset source_;
  std::set<int> unreadable_;
  std::vector<io::Frame> frames_;
  int reads_ = 0;
};

struct Delivered {
  int id = 0;
  double timestamp = 0.0;
  SteadyClock::time_point released;
  bool on_demand = false;
  int reads_so_far = 0;  // dataset reads when the frame was delivered
};

std::vector<Delivered> ReadAll(ReaderTestDataset& dataset, ReaderSettings settings,
                               ReaderCounts& counts) {
  SystemConfig config;
  FrameReader reader(dataset, config, settings, counts);
  std::vector<Delivered> delivered;
  reader.Run([&](TimedFrame timed) {
    delivered.push_back({timed.frame->id, timed.frame->timestamp, timed.released, timed.on_demand,
                         dataset.reads()});
    return true;
  });
  return delivered;
}

ReaderSettings RealTime(double fps) {
  ReaderSettings settings;
  settings.realtime = true;
  settings.fps = fps;
  return settings;
}

TEST(FrameReader, PreloadDecodesEveryFrameBeforeTheFirstIsReleased) {
  ReaderTestDataset dataset(6, {3});
  ReaderCounts counts;
  ReaderSettings settings = RealTime(200.0);
  settings.preload = true;
  SystemConfig config;
  FrameReader reader(dataset, config, settings, counts);
  std::vector<Delivered> delivered;
  reader.Run([&](TimedFrame timed) {
    delivered.push_back({timed.frame->id, 0.0, timed.released, false, dataset.reads()});
    return true;
  });
  ASSERT_EQ(delivered.size(), 5u);
  for (const Delivered& d : delivered) EXPECT_EQ(d.reads_so_far, 6);  // all read before
  EXPECT_EQ(delivered[2].id, 2);
  EXPECT_EQ(delivered[3].id, 4);  // the damaged frame is skipped, counted
  EXPECT_EQ(counts.unreadable.load(), 1);
  EXPECT_EQ(counts.read.load(), 5);
  EXPECT_EQ(reader.preloaded(), 5);
}

TEST(FrameReader, FramesThatDoNotFitInThePreloadLimitAreReadWhenDue) {
  ReaderTestDataset dataset(4);
  ReaderCounts counts;
  ReaderSettings settings = RealTime(200.0);
  settings.preload = true;
  settings.max_preload_bytes = 64 * 48 * 3 * 3;  // three of the four frames
  const std::vector<Delivered> delivered = ReadAll(dataset, settings, counts);
  ASSERT_EQ(delivered.size(), 4u);
  for (std::size_t i = 0; i < delivered.size(); ++i) {
    EXPECT_EQ(delivered[i].reads_so_far, static_cast<int>(i) + 1);
  }
}

TEST(FrameReader, NoPreloadOfflineEvenWhenAskedFor) {
  ReaderTestDataset dataset(3);
  ReaderCounts counts;
  ReaderSettings settings;  // not real time
  settings.preload = true;
  const std::vector<Delivered> delivered = ReadAll(dataset, settings, counts);
  ASSERT_EQ(delivered.size(), 3u);
  EXPECT_EQ(delivered[0].reads_so_far, 1);
}

// While the consumer initializes and is slower than the frames, the clock stands (DSO
// resets its start time until it is initialized): each held frame goes out once the
// consumer has taken the last one, and the frames after the hold are due at their offsets
// from the first of them.
TEST(FrameReader, HeldClockStandsWhileTheConsumerIsSlowThenRunsOn) {
  ReaderTestDataset dataset(8);
  ReaderCounts counts;
  std::atomic<bool> initializing{true};
  ReaderSettings settings = RealTime(0.0);  // the timestamps (30 fps)
  settings.hold_clock = &initializing;
  SystemConfig config;
  FrameReader reader(dataset, config, settings, counts);
  std::vector<Delivered> delivered;
  reader.Run([&](TimedFrame timed) {
    delivered.push_back(
        {timed.frame->id, timed.frame->timestamp, timed.released, timed.on_demand, 0});
    if (timed.on_demand) std::this_thread::sleep_for(std::chrono::milliseconds(80));
    if (delivered.size() == 3) initializing = false;  // the third frame completes it
    return true;
  });
  ASSERT_EQ(delivered.size(), 8u);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(delivered[i].on_demand) << i;
  for (int i = 3; i < 8; ++i) {
    EXPECT_FALSE(delivered[i].on_demand) << i;
    // Due times: exactly the timestamp offsets from frame 3 (to the clock's resolution).
    const double due_offset =
        duration<double>(delivered[i].released - delivered[3].released).count();
    EXPECT_NEAR(due_offset, delivered[i].timestamp - delivered[3].timestamp, 1e-6) << i;
  }
  // Three frames 80 ms late each (the sleeps above).
  EXPECT_GE(reader.held_s(), 3 * 0.080 - 1e-3);  // a lower bound: scheduling only adds
}

// A consumer faster than the frames during the hold gets them as a camera would, never
// before they are due.
TEST(FrameReader, HeldClockNeverReleasesAFrameEarly) {
  ReaderTestDataset dataset(6);
  ReaderCounts counts;
  std::atomic<bool> initializing{true};
  ReaderSettings settings = RealTime(0.0);
  settings.hold_clock = &initializing;
  SystemConfig config;
  FrameReader reader(dataset, config, settings, counts);
  std::vector<SteadyClock::time_point> taken;
  std::vector<double> timestamps;
  reader.Run([&](TimedFrame timed) {
    EXPECT_TRUE(timed.on_demand);
    taken.push_back(SteadyClock::now());
    timestamps.push_back(timed.frame->timestamp);
    return true;
  });
  ASSERT_EQ(taken.size(), 6u);
  for (std::size_t i = 1; i < taken.size(); ++i) {
    EXPECT_GE(duration<double>(taken[i] - taken[0]).count(), timestamps[i] - timestamps[0] - 1e-4)
        << i;
  }
  // (How long the clock stood here is the scheduler's business, not asserted: a wall-clock
  // bound would fail on a loaded machine.)
}

TEST(FrameReader, WithoutAHoldFramesAreDueAtTheirTimestamps) {
  ReaderTestDataset dataset(5);
  ReaderCounts counts;
  const std::vector<Delivered> delivered = ReadAll(dataset, RealTime(0.0), counts);
  ASSERT_EQ(delivered.size(), 5u);
  for (const Delivered& d : delivered) {
    EXPECT_FALSE(d.on_demand);
    EXPECT_NEAR(duration<double>(d.released - delivered[0].released).count(),
                d.timestamp - delivered[0].timestamp, 1e-6);
  }
}

}  // namespace
}  // namespace mgso::system
