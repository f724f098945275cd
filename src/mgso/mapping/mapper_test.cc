#include "mgso/mapping/mapper.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/splat/gaussians.h"
#include "mgso/util/error.h"
#include "mgso/util/random.h"

namespace mgso::mapping {
namespace {

constexpr int kMapperWidth = 64;
constexpr int kMapperHeight = 48;

PinholeCamera MapperTestCamera() {
  PinholeCamera camera;
  camera.width = kMapperWidth;
  camera.height = kMapperHeight;
  camera.fx = camera.fy = 50.0;
  camera.cx = 31.5;
  camera.cy = 23.5;
  return camera;
}

SE3d Pose(double x, double yaw = 0.0) {
  return SE3d(SO3d::Exp(Vec3d(0.0, yaw, 0.0)), Vec3d(x, 0.0, 0.0));
}

std::shared_ptr<const ImageRgb8> NoiseImage(std::uint64_t seed) {
  SplitMix64 rng(seed);
  auto image = std::make_shared<ImageRgb8>(kMapperWidth, kMapperHeight);
  for (std::size_t k = 0; k < image->num_values(); ++k) {
    image->data()[k] = static_cast<std::uint8_t>(rng.Below(256));
  }
  return image;
}

// A textured plane 2 m ahead: every 2nd pixel a point coloured by the image.
std::vector<odometry::KeyframePoint> ImagePoints(const ImageRgb8& image) {
  std::vector<odometry::KeyframePoint> points;
  for (int y = 0; y < kMapperHeight; y += 2) {
    for (int x = 0; x < kMapperWidth; x += 2) {
      odometry::KeyframePoint p;
      p.u = static_cast<float>(x);
      p.v = static_cast<float>(y);
      p.idepth = 0.5f;
      for (int c = 0; c < 3; ++c) p.rgb[static_cast<std::size_t>(c)] = image(x, y, c) / 255.0f;
      points.push_back(p);
    }
  }
  return points;
}

odometry::KeyframeEvent Keyframe(int id, int segment, const SE3d& pose, bool with_points = true) {
  odometry::KeyframeEvent event;
  event.keyframe_id = id;
  event.frame_id = 3 * id;
  event.segment = segment;
  event.world_from_cam = pose;
  event.rgb = NoiseImage(static_cast<std::uint64_t>(id));
  if (with_points) event.points = ImagePoints(*event.rgb);
  return event;
}

MapperOptions TestOptions() {
  MapperOptions options;
  options.seeding.min_new_points = 1;
  options.trainer.render.num_threads = 1;
  return options;
}

// DSO's brightness of a frame: exposure time t, affine (a, b) with b in 8-bit levels;
// `timed`: t is a recorded exposure time (else the odometry's 1).
odometry::FrameBrightness Brightness(double exposure, double a, double b, bool timed = false) {
  return {true, timed, exposure, a, b};
}

TEST(Mapper, AffineExposureRelatesEveryKeyframeToTheFirstOnesColours) {
  MapperOptions options = TestOptions();
  options.exposure = "affine";
  Mapper mapper(options, MapperTestCamera());
  EXPECT_TRUE(mapper.ExposureOf(0, Brightness(5.0, 0.0, 0.0)).identity());  // no segment yet
  odometry::KeyframeEvent first = Keyframe(1, 0, Pose(0.0));
  first.brightness = Brightness(10.0, 0.2, 4.0);
  mapper.Handle(first);
  // I = t·e^a·B + b: a frame at half the exposure time, a = 0.3 and b = 10 sees
  // g = 5·e^0.3 / (10·e^0.2) times the first keyframe's colours, plus (10 − g·4)/255.
  const splat::ColourAffine half = mapper.ExposureOf(0, Brightness(5.0, 0.3, 10.0));
  const double gain = 5.0 * std::exp(0.3) / (10.0 * std::exp(0.2));
  EXPECT_NEAR(half.gain, gain, 1e-6);
  EXPECT_NEAR(half.offset, (10.0 - gain * 4.0) / 255.0, 1e-7);
  EXPECT_TRUE(mapper.ExposureOf(0, first.brightness).identity());
  EXPECT_TRUE(mapper.ExposureOf(0, odometry::FrameBrightness{}).identity());  // unknown

  MapperOptions off = TestOptions();
  off.exposure = "off";
  Mapper plain(off, MapperTestCamera());
  plain.Handle(first);
  EXPECT_TRUE(plain.ExposureOf(0, Brightness(5.0, 0.3, 10.0)).identity());
}

TEST(Mapper, RecordedExposureTimesAloneSetTheGainWhereBothFramesHaveThem) {
  odometry::KeyframeEvent first = Keyframe(1, 0, Pose(0.0));
  first.brightness = Brightness(10.0, 0.2, 4.0, /*timed=*/true);
  const odometry::FrameBrightness timed = Brightness(5.0, 0.3, 10.0, true);
  const odometry::FrameBrightness untimed = Brightness(1.0, 0.3, 10.0, false);
  const double affine_gain = 5.0 * std::exp(0.3) / (10.0 * std::exp(0.2));
  for (const char* mode : {"auto", "times", "affine"}) {
    SCOPED_TRACE(mode);
    MapperOptions options = TestOptions();
    options.exposure = mode;
    Mapper mapper(options, MapperTestCamera());
    mapper.Handle(first);
    const splat::ColourAffine with_times = mapper.ExposureOf(0, timed);
    const splat::ColourAffine without = mapper.ExposureOf(0, untimed);
    if (std::string(mode) == "affine") {
      EXPECT_NEAR(with_times.gain, affine_gain, 1e-6);
      EXPECT_NEAR(with_times.offset, (10.0 - affine_gain * 4.0) / 255.0, 1e-7);
    } else {
      // The times explain the brightness: half the exposure, half the gain, no offset.
      EXPECT_FLOAT_EQ(with_times.gain, 0.5f);
      EXPECT_EQ(with_times.offset, 0.0f);
    }
    if (std::string(mode) == "affine") {
      EXPECT_NEAR(without.gain, 1.0 * std::exp(0.3) / (10.0 * std::exp(0.2)), 1e-6);
    } else {
      EXPECT_TRUE(without.identity());  // no times to go by (auto leaves a, b alone)
    }
  }
  MapperOptions bad = TestOptions();
  bad.exposure = "sometimes";
  EXPECT_THROW(bad.Validate(), InputError);
}

TEST(Mapper, SeedsOfADarkerKeyframeGetTheReferenceColours) {
  // Two keyframes of one segment far apart (nothing the first seeds covers the second's
  // view); the second at half the exposure time.
  const odometry::FrameBrightness reference = Brightness(10.0, 0.0, 0.0, /*timed=*/true);
  const odometry::FrameBrightness darker = Brightness(5.0, 0.0, 0.0, /*timed=*/true);
  odometry::KeyframeEvent first = Keyframe(1, 0, Pose(0.0));
  first.brightness = reference;
  odometry::KeyframeEvent second = Keyframe(2, 0, Pose(50.0));
  second.brightness = darker;
  for (odometry::KeyframePoint& p : second.points) {
    for (float& c : p.rgb) c *= 0.5f;  // what the darker image shows
  }
  const std::vector<odometry::KeyframePoint> bright = Keyframe(2, 0, Pose(50.0)).points;
  for (const bool compensate : {true, false}) {
    MapperOptions options = TestOptions();
    options.exposure = compensate ? "auto" : "off";
    Mapper mapper(options, MapperTestCamera());
    mapper.Handle(first);
    const int before = mapper.Map(0).size();
    mapper.Handle(second);
    const splat::Gaussians& map = mapper.Map(0);
    ASSERT_EQ(map.size() - before, static_cast<int>(bright.size()));
    double worst = 0.0;
    for (int i = 0; i < static_cast<int>(bright.size()); ++i) {
      for (int c = 0; c < 3; ++c) {
        const float colour =
            0.5f + splat::kShC0 * map.color[3 * static_cast<std::size_t>(before + i) + c];
        const float expected = bright[static_cast<std::size_t>(i)].rgb[static_cast<std::size_t>(c)];
        worst = std::max(worst, static_cast<double>(std::abs(colour - expected)));
      }
    }
    if (compensate) {
      EXPECT_LT(worst, 1e-5) << "seeded at the reference exposure's colours";
    } else {
      EXPECT_GT(worst, 0.2) << "seeded at the darker image's colours";
    }
  }
}

TEST(Mapper, NothingToTrainWithoutKeyframesAndGaussians) {
  Mapper mapper(TestOptions(), MapperTestCamera());
  EXPECT_FALSE(mapper.TrainStep());
  EXPECT_EQ(mapper.output_segment(), -1);
  EXPECT_TRUE(mapper.FinalMap().empty());
  mapper.Handle(odometry::SegmentStartEvent{0, 0});
  EXPECT_FALSE(mapper.TrainStep());
  mapper.Handle(Keyframe(1, 0, Pose(0.0), /*with_points=*/false));
  EXPECT_EQ(mapper.num_keyframes(), 1);
  EXPECT_FALSE(mapper.TrainStep());  // a keyframe but no Gaussian yet
  odometry::WindowUpdateEvent update;
  update.keyframes.push_back({1, Pose(0.0), ImagePoints(*NoiseImage(1)), {}});
  mapper.Handle(update);
  EXPECT_GT(mapper.num_gaussians(), 0);
  EXPECT_TRUE(mapper.TrainStep());
  EXPECT_EQ(mapper.iterations(), 1);
}

// Received events wait for SeedPending; passes asked of one keyframe meanwhile coalesce
// into one with the last points, a final pass stays final; the result equals handling
// only the last event of each keyframe.
TEST(Mapper, ReceivedSeedingPassesCoalescePerKeyframe) {
  const std::vector<odometry::KeyframePoint> all = ImagePoints(*NoiseImage(1));
  // The first update knows a third of the points, the second all of them.
  const std::vector<odometry::KeyframePoint> some(all.begin(), all.begin() + all.size() / 3);
  auto update = [](const std::vector<odometry::KeyframePoint>& points) {
    odometry::WindowUpdateEvent event;
    event.keyframes.push_back({1, Pose(0.0), points, {}});
    return event;
  };

  Mapper received(TestOptions(), MapperTestCamera());
  received.Receive(Keyframe(1, 0, Pose(0.0), /*with_points=*/false));
  received.Receive(update(some));
  received.Receive(update(all));
  EXPECT_EQ(received.pending_seed_passes(), 1);
  EXPECT_EQ(received.num_gaussians(), 0);  // nothing seeded before SeedPending
  EXPECT_EQ(received.stats().seeding_coalesced, 2);
  received.SeedPending();
  EXPECT_EQ(received.pending_seed_passes(), 0);
  EXPECT_EQ(received.stats().seeding_passes, 1);

  Mapper handled(TestOptions(), MapperTestCamera());
  handled.Handle(Keyframe(1, 0, Pose(0.0), /*with_points=*/false));
  handled.Handle(update(all));
  EXPECT_EQ(received.FinalMap().position, handled.FinalMap().position);
  EXPECT_EQ(received.FinalMap().color, handled.FinalMap().color);
  EXPECT_GT(handled.num_gaussians(), static_cast<int>(some.size()));

  // An update then the final event: one final pass; the keyframe seeds no more.
  Mapper finals(TestOptions(), MapperTestCamera());
  finals.Receive(Keyframe(1, 0, Pose(0.0), /*with_points=*/false));
  finals.Receive(update(some));
  odometry::KeyframeFinalEvent final_event;
  final_event.keyframe_id = 1;
  final_event.world_from_cam = Pose(0.0);
  final_event.points = all;
  finals.Receive(final_event);
  EXPECT_FALSE(finals.KeyframeInfo(0, 1)->final);
  EXPECT_TRUE(finals.TrainStep());  // seeds what is pending first
  EXPECT_TRUE(finals.KeyframeInfo(0, 1)->final);
  EXPECT_EQ(finals.stats().seeding_passes, 1);
  EXPECT_EQ(finals.stats().gaussians_seeded, handled.stats().gaussians_seeded);
  finals.Receive(update(all));  // too late: the keyframe is final
  finals.SeedPending();
  EXPECT_EQ(finals.stats().seeding_passes, 1);
}

TEST(Mapper, EachKeyframeFollowsThePyramidSchedule) {
  MapperOptions options = TestOptions();
  options.pyramid.sub_level_uses = {2, 3};
  Mapper mapper(options, MapperTestCamera());
  mapper.Handle(Keyframe(1, 0, Pose(0.0)));
  std::vector<int> levels;
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(mapper.TrainStep());
    const MapperStepInfo& step = mapper.last_step();
    levels.push_back(step.level);
    EXPECT_EQ(step.width, kMapperWidth >> step.level);
    EXPECT_EQ(step.height, kMapperHeight >> step.level);
  }
  EXPECT_EQ(levels, (std::vector<int>{2, 2, 1, 1, 1, 0, 0, 0}));
  EXPECT_EQ(mapper.stats().iterations_per_level, (std::vector<int>{3, 3, 2}));

  // A second keyframe starts its own schedule at the coarsest level, and being new it is
  // drawn before the first one gets another turn.
  mapper.Handle(Keyframe(2, 0, Pose(0.1)));
  ASSERT_TRUE(mapper.TrainStep());
  EXPECT_EQ(mapper.last_step().keyframe_id, 2);
  EXPECT_EQ(mapper.last_step().level, 2);
}

TEST(Mapper, PoseUpdatesMoveTheTrainingViews) {
  MapperOptions options = TestOptions();
  options.pyramid.sub_level_uses = {};
  Mapper mapper(options, MapperTestCamera());
  mapper.Handle(Keyframe(1, 0, Pose(0.0)));
  const std::vector<float> seeded_positions = mapper.Map(0).position;
  ASSERT_TRUE(mapper.TrainStep());
  EXPECT_TRUE(mapper.last_step().world_from_cam.matrix().isApprox(Pose(0.0).matrix(), 0.0));

  odometry::WindowUpdateEvent update;
  update.keyframes.push_back({1, Pose(0.05, 0.02), {}, {}});
  update.keyframes.push_back({99, Pose(1.0), {}, {}});  // never announced: ignored
  mapper.Handle(update);
  EXPECT_TRUE(
      mapper.KeyframeInfo(0, 1)->world_from_cam.matrix().isApprox(Pose(0.05, 0.02).matrix(), 0.0));
  EXPECT_EQ(mapper.stats().unknown_keyframe_events, 1);
  ASSERT_TRUE(mapper.TrainStep());
  EXPECT_TRUE(mapper.last_step().world_from_cam.matrix().isApprox(Pose(0.05, 0.02).matrix(), 0.0));

  odometry::KeyframeFinalEvent final_event;
  final_event.keyframe_id = 1;
  final_event.world_from_cam = Pose(0.07, -0.01);
  mapper.Handle(final_event);
  ASSERT_TRUE(mapper.TrainStep());
  EXPECT_TRUE(mapper.last_step().world_from_cam.matrix().isApprox(Pose(0.07, -0.01).matrix(), 0.0));
  EXPECT_EQ(mapper.stats().pose_updates, 2);
  const std::optional<MapperKeyframeInfo> info = mapper.KeyframeInfo(0, 1);
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->uses, 3);
  EXPECT_EQ(info->frame_id, 3);
  EXPECT_TRUE(info->final);
  EXPECT_FALSE(mapper.KeyframeInfo(0, 2).has_value());

  // Without anchoring only training moves the Gaussians (by small steps), not the pose
  // updates.
  options.anchor_gaussians = false;
  Mapper untrained(options, MapperTestCamera());
  untrained.Handle(Keyframe(1, 0, Pose(0.0)));
  untrained.Handle(update);
  untrained.Handle(final_event);
  EXPECT_EQ(untrained.Map(0).position, seeded_positions);
  EXPECT_EQ(untrained.stats().gaussians_moved, 0);
}

// Anchored (the default): a keyframe's pose update moves the Gaussians it seeded by the same
// rigid motion, new · old⁻¹, and leaves the other keyframes' alone.
TEST(Mapper, PoseUpdatesMoveTheGaussiansOfTheirKeyframe) {
  MapperOptions options = TestOptions();
  Mapper mapper(options, MapperTestCamera());
  mapper.Handle(Keyframe(1, 0, Pose(0.0)));
  mapper.Handle(Keyframe(2, 0, Pose(0.4, 0.3)));
  const splat::Gaussians before = mapper.Map(0);
  const std::vector<std::int32_t> hosts = mapper.HostKeyframes(0);
  ASSERT_EQ(static_cast<int>(hosts.size()), before.size());
  const auto hosted_by = [&](int id) { return std::count(hosts.begin(), hosts.end(), id); };
  ASSERT_GT(hosted_by(1), 0);
  ASSERT_GT(hosted_by(2), 0);

  const SE3d moved = Pose(0.45, 0.25);  // keyframe 2 refined by the window
  odometry::WindowUpdateEvent update;
  update.keyframes.push_back({2, moved, {}, {}});
  mapper.Handle(update);
  const SE3d motion = moved * Pose(0.4, 0.3).Inverse();
  const splat::Gaussians& after = mapper.Map(0);
  ASSERT_EQ(after.size(), before.size());
  for (int i = 0; i < after.size(); ++i) {
    const Vec3d p0(before.position[3 * i], before.position[3 * i + 1], before.position[3 * i + 2]);
    const Vec3d p1(after.position[3 * i], after.position[3 * i + 1], after.position[3 * i + 2]);
    const Vec3d expected = hosts[static_cast<std::size_t>(i)] == 2 ? motion * p0 : p0;
    ASSERT_LT((p1 - expected).norm(), 1e-5) << "row " << i << " of keyframe " << hosts[i];
  }
  EXPECT_EQ(mapper.stats().gaussians_moved, hosted_by(2));
  // Seen from the moved keyframe, its Gaussians are where they were from the old pose.
  for (int i = 0; i < after.size(); ++i) {
    if (hosts[static_cast<std::size_t>(i)] != 2) continue;
    const Vec3d p0(before.position[3 * i], before.position[3 * i + 1], before.position[3 * i + 2]);
    const Vec3d p1(after.position[3 * i], after.position[3 * i + 1], after.position[3 * i + 2]);
    ASSERT_LT((moved.Inverse() * p1 - Pose(0.4, 0.3).Inverse() * p0).norm(), 1e-5);
  }
}

// Clones and split children inherit their parent's host: the hosts stay one per row
// through densification (every 20 iterations here) and name announced keyframes.
TEST(Mapper, HostsFollowTheirRowsThroughDensification) {
  MapperOptions options = TestOptions();
  options.trainer.densification.interval = 20;
  Mapper mapper(options, MapperTestCamera());
  for (int id = 1; id <= 3; ++id) {
    mapper.Handle(Keyframe(id, 0, Pose(0.2 * id, 0.05 * id)));
    for (int i = 0; i < 25; ++i) ASSERT_TRUE(mapper.TrainStep());
  }
  ASSERT_GT(mapper.stats().densify_steps, 0);
  ASSERT_GT(mapper.stats().cloned + mapper.stats().split, 0);
  const std::vector<std::int32_t> hosts = mapper.HostKeyframes(0);
  ASSERT_EQ(static_cast<int>(hosts.size()), mapper.Map(0).size());
  for (const std::int32_t host : hosts) ASSERT_TRUE(host >= 1 && host <= 3) << host;
  EXPECT_TRUE(mapper.HostKeyframes(7).empty());
}

// Ids (what the live viewer diffs by) are unique, survive training and densification with
// their row's Gaussian (one training step moves it by little), and new rows (seeded, cloned,
// split children) get ids never used before.
TEST(Mapper, GaussianIdsFollowTheirGaussiansThroughDensification) {
  MapperOptions options = TestOptions();
  options.trainer.densification.interval = 20;
  Mapper mapper(options, MapperTestCamera());
  std::uint32_t max_id_seen = 0;
  int densify_steps_checked = 0;
  int new_rows_in_densify_steps = 0;
  for (int id = 1; id <= 3; ++id) {
    mapper.Handle(Keyframe(id, 0, Pose(0.2 * id, 0.05 * id)));
    for (int i = 0; i < 25; ++i) {
      const std::vector<std::uint32_t> ids_before = mapper.Ids(0);
      const std::vector<float> positions_before = mapper.Map(0).position;
      ASSERT_EQ(static_cast<int>(ids_before.size()), mapper.Map(0).size());
      std::map<std::uint32_t, int> row_before;
      for (std::size_t r = 0; r < ids_before.size(); ++r) {
        ASSERT_TRUE(row_before.emplace(ids_before[r], static_cast<int>(r)).second)
            << "id " << ids_before[r] << " twice";
      }
      for (const std::uint32_t known : ids_before) max_id_seen = std::max(max_id_seen, known);
      const int densify_steps = mapper.stats().densify_steps;
      ASSERT_TRUE(mapper.TrainStep());

      const std::vector<std::uint32_t> ids = mapper.Ids(0);
      const splat::Gaussians& map = mapper.Map(0);
      ASSERT_EQ(static_cast<int>(ids.size()), map.size());
      std::set<std::uint32_t> unique(ids.begin(), ids.end());
      ASSERT_EQ(unique.size(), ids.size());
      int new_rows = 0;
      for (std::size_t r = 0; r < ids.size(); ++r) {
        const auto found = row_before.find(ids[r]);
        if (found == row_before.end()) {
          ASSERT_GT(ids[r], max_id_seen) << "a new row reused an id";
          ++new_rows;
          continue;
        }
        for (int k = 0; k < 3; ++k) {
          ASSERT_NEAR(map.position[3 * r + k], positions_before[3 * found->second + k], 0.05)
              << "id " << ids[r] << " now names another Gaussian";
        }
      }
      if (mapper.stats().densify_steps > densify_steps) {
        ++densify_steps_checked;
        new_rows_in_densify_steps += new_rows;
      } else {
        ASSERT_EQ(new_rows, 0);
        ASSERT_EQ(ids, ids_before);
      }
    }
  }
  EXPECT_GT(densify_steps_checked, 0);
  EXPECT_EQ(
      new_rows_in_densify_steps,
      mapper.stats().cloned + mapper.stats().split * options.trainer.densification.split_count);
  EXPECT_TRUE(mapper.Ids(7).empty());
}

TEST(Mapper, SegmentsKeepSeparateMapsAndTheLargestIsTheOutput) {
  Mapper mapper(TestOptions(), MapperTestCamera());
  mapper.Handle(odometry::SegmentStartEvent{0, 0});
  mapper.Handle(Keyframe(1, 0, Pose(0.0)));
  mapper.Handle(Keyframe(2, 0, Pose(0.5)));
  const int segment0_gaussians = mapper.Map(0).size();
  ASSERT_GT(segment0_gaussians, 0);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(mapper.TrainStep());
  EXPECT_EQ(mapper.last_step().segment, 0);

  // Tracking lost: segment 1 starts with its own world. Until it has a Gaussian the
  // mapper keeps training segment 0.
  mapper.Handle(odometry::SegmentStartEvent{1, 40});
  EXPECT_EQ(mapper.current_segment(), 1);
  ASSERT_TRUE(mapper.TrainStep());
  EXPECT_EQ(mapper.last_step().segment, 0);
  mapper.Handle(Keyframe(3, 1, Pose(0.0)));
  ASSERT_TRUE(mapper.TrainStep());
  EXPECT_EQ(mapper.last_step().segment, 1);
  EXPECT_EQ(mapper.last_step().keyframe_id, 3);
  EXPECT_EQ(mapper.output_segment(), 0);
  EXPECT_EQ(mapper.FinalMap().size(), mapper.Map(0).size());
  EXPECT_EQ(mapper.segments(), (std::vector<int>{0, 1}));
  EXPECT_EQ(mapper.KeyframeIds(1), (std::vector<int>{3}));

  // Segment 1 sees the same pose as keyframe 1 of segment 0 but has its own, separate map:
  // keyframe 3 seeded all its points although segment 0's map covers that view.
  EXPECT_EQ(mapper.Map(1).size(), static_cast<int>(ImagePoints(*NoiseImage(3)).size()));
  // Updates name their segment: keyframe 3 is unknown in segment 0.
  odometry::WindowUpdateEvent wrong;
  wrong.segment = 0;
  wrong.keyframes.push_back({3, Pose(2.0), {}, {}});
  mapper.Handle(wrong);
  EXPECT_TRUE(mapper.KeyframeInfo(1, 3)->world_from_cam.matrix().isApprox(Pose(0.0).matrix(), 0.0));
  EXPECT_EQ(mapper.stats().unknown_keyframe_events, 1);

  // Segment 0 is closed: its keyframes take pose updates but seed no more, even where
  // its map is empty.
  const int closed_size = mapper.Map(0).size();
  odometry::WindowUpdateEvent late;
  late.keyframes.push_back({2, Pose(5.0, 1.5), ImagePoints(*NoiseImage(2)), {}});
  mapper.Handle(late);
  EXPECT_EQ(mapper.Map(0).size(), closed_size);
  EXPECT_TRUE(
      mapper.KeyframeInfo(0, 2)->world_from_cam.matrix().isApprox(Pose(5.0, 1.5).matrix(), 0.0));
  EXPECT_TRUE(mapper.KeyframeInfo(0, 2)->final);

  mapper.Handle(Keyframe(4, 1, Pose(0.3)));
  mapper.Handle(Keyframe(5, 1, Pose(0.6)));
  EXPECT_EQ(mapper.output_segment(), 1);
  EXPECT_EQ(mapper.stats().segments, 2);
  EXPECT_EQ(mapper.stats().keyframes, 5);

  const ImageRgb8 render0 = mapper.Render(0, Pose(0.0));
  const ImageRgb8 render1 = mapper.Render(1, Pose(0.0));
  EXPECT_EQ(render0.width(), kMapperWidth);
  EXPECT_NE(std::vector<std::uint8_t>(render0.data(), render0.data() + render0.num_values()),
            std::vector<std::uint8_t>(render1.data(), render1.data() + render1.num_values()));
  const ImageRgb8 nothing = mapper.Render(7, Pose(0.0));  // no such segment: background
  for (std::size_t k = 0; k < nothing.num_values(); ++k) ASSERT_EQ(nothing.data()[k], 0);
  EXPECT_TRUE(mapper.TrainStep(0));
  EXPECT_EQ(mapper.last_step().segment, 0);
  EXPECT_FALSE(mapper.TrainStep(7));
}

struct MapperRun {
  splat::Gaussians seeded;     // the map before any training
  splat::Gaussians trained;    // after the run
  std::vector<int> keyframes;  // drawn by every step
  std::vector<int> levels;
  std::vector<int> sizes;  // Gaussians after every step
};

// Three keyframes, 15 steps after each (interleaved = true: seeding then sees the trained
// map), or all three first and then 45 steps.
// threads, priority: the renderers' pools after construction (Mapper::SetRenderThreads).
MapperRun RunMapper(std::uint64_t seed, int densify_interval, bool interleaved, int threads = 2,
                    std::string_view priority = "normal") {
  MapperOptions options = TestOptions();
  options.seed = seed;
  options.trainer.densification.interval = densify_interval;
  options.trainer.render.num_threads = 2;
  Mapper mapper(options, MapperTestCamera());
  mapper.SetRenderThreads(threads, priority);
  Mapper seeding_only(options, MapperTestCamera());
  MapperRun run;
  auto train = [&](int steps) {
    for (int i = 0; i < steps; ++i) {
      mapper.TrainStep();
      run.keyframes.push_back(mapper.last_step().keyframe_id);
      run.levels.push_back(mapper.last_step().level);
      run.sizes.push_back(mapper.last_step().num_gaussians);
    }
  };
  for (int id = 1; id <= 3; ++id) {
    const odometry::KeyframeEvent event = Keyframe(id, 0, Pose(0.2 * id, 0.05 * id));
    mapper.Handle(event);
    seeding_only.Handle(event);
    if (interleaved) train(15);
  }
  if (!interleaved) train(45);
  run.seeded = seeding_only.FinalMap();
  run.trained = mapper.FinalMap();
  return run;
}

TEST(Mapper, SameEventsAndSeedGiveTheSameRun) {
  const MapperRun a = RunMapper(5, 20, true);  // densification inside the run
  const MapperRun b = RunMapper(5, 20, true);
  EXPECT_EQ(a.keyframes, b.keyframes);
  EXPECT_EQ(a.levels, b.levels);
  EXPECT_EQ(a.seeded.position, b.seeded.position);
  EXPECT_EQ(a.seeded.log_scale, b.seeded.log_scale);
  EXPECT_EQ(a.seeded.color, b.seeded.color);
  const MapperRun c = RunMapper(6, 20, true);
  EXPECT_NE(a.keyframes, c.keyframes);
}

// The same keyframe draws, map sizes and trained map, bit for bit.
void ExpectSameRun(const MapperRun& a, const MapperRun& b) {
  EXPECT_EQ(a.keyframes, b.keyframes);
  EXPECT_EQ(a.sizes, b.sizes);
  ASSERT_EQ(a.trained.size(), b.trained.size());
  EXPECT_EQ(a.trained.position, b.trained.position);
  EXPECT_EQ(a.trained.log_scale, b.trained.log_scale);
  EXPECT_EQ(a.trained.rotation, b.trained.rotation);
  EXPECT_EQ(a.trained.opacity_logit, b.trained.opacity_logit);
  EXPECT_EQ(a.trained.color, b.trained.color);
}

TEST(Mapper, SameEventsAndSeedGiveTheSameTrainedMap) {
  // Bit for bit, with seeding interleaved with training and densification inside the run
  // (splat::Adam uses the exact square root, so nothing depends on heap addresses).
  for (const bool interleaved : {false, true}) {
    ExpectSameRun(RunMapper(5, interleaved ? 20 : 1000000, interleaved),
                  RunMapper(5, interleaved ? 20 : 1000000, interleaved));
  }
}

// The real-time runner's pools (helpers of the mapping thread's own at SCHED_IDLE) train
// the same map as one thread, bit for bit: every parallel stage writes disjoint outputs or
// reduces in a fixed order. Also covers a segment's trainer created after the switch.
TEST(Mapper, IdleHelperThreadsTrainTheSameMapAsOneThread) {
  ExpectSameRun(RunMapper(5, 20, true, 1), RunMapper(5, 20, true, 3, "idle"));
}

TEST(Mapper, BadKeyframesAndCamerasAreInputErrors) {
  Mapper mapper(TestOptions(), MapperTestCamera());
  odometry::KeyframeEvent no_image = Keyframe(1, 0, Pose(0.0));
  no_image.rgb = nullptr;
  EXPECT_THROW(mapper.Handle(no_image), InputError);
  odometry::KeyframeEvent wrong_size = Keyframe(1, 0, Pose(0.0));
  wrong_size.rgb = std::make_shared<const ImageRgb8>(kMapperWidth / 2, kMapperHeight);
  EXPECT_THROW(mapper.Handle(wrong_size), InputError);
  EXPECT_EQ(mapper.num_keyframes(), 0);

  PinholeCamera tiny = MapperTestCamera();
  tiny.width = 3;
  EXPECT_THROW(Mapper(TestOptions(), tiny), InputError);
  MapperOptions bad = TestOptions();
  bad.seeding.render_level = 9;
  EXPECT_THROW(Mapper(bad, MapperTestCamera()), InputError);
}

}  // namespace
}  // namespace mgso::mapping
