#include "mgso/odometry/front_end/initializer.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/testing/odometry_test_util.h"
#include "mgso/util/error.h"

namespace mgso::odometry {
namespace {

using testing::RotationErrorDeg;
using testing::SyntheticScene;
using testing::SyntheticView;

double AngleDeg(const Vec3d& a, const Vec3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 /
         std::numbers::pi;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

const SyntheticScene& Room() {
  static const SyntheticScene* room = new SyntheticScene("room");
  return *room;
}

struct InitializationRun {
  InitializerStatus status = InitializerStatus::kTracking;
  int frames = 0;
  SE3d true_frame_from_first;
  SyntheticView first;
};

// Tracks the views at first·first_from_frame(i), i = 1.., until the initializer is ready,
// fails or max_frames are used.
template <typename Motion>
InitializationRun RunUntilReady(Initializer* initializer, const SE3d& world_from_first,
                                Motion first_from_frame, int max_frames = 14) {
  InitializationRun run;
  run.first = Room().View(world_from_first);
  initializer->SetFirst(run.first.frame);
  for (int i = 1; i <= max_frames; ++i) {
    const SE3d motion = first_from_frame(i);
    const SyntheticView view = Room().View(world_from_first * motion);
    run.status = initializer->TrackFrame(*view.frame);
    run.frames = i;
    run.true_frame_from_first = motion.Inverse();
    if (run.status == InitializerStatus::kReady || run.status == InitializerStatus::kFailed) {
      break;
    }
  }
  return run;
}

struct DepthError {
  double median_relative = 0;
  int checked = 0;
};

// Inverse depths against the truth after the best single scale (the initializer's scale is
// arbitrary), leaving out occlusion edges.
DepthError CompareDepths(const std::vector<InitialPoint>& points, const SyntheticView& first) {
  std::vector<double> estimated, truth;
  for (const InitialPoint& p : points) {
    const int x = static_cast<int>(p.u);
    const int y = static_cast<int>(p.v);
    const float z = first.depth(x, y);
    if (!(z > 0.05f) || testing::OnDepthEdge(first.depth, x, y)) continue;
    estimated.push_back(p.idepth);
    truth.push_back(1.0 / double{z});
  }
  DepthError error;
  error.checked = static_cast<int>(estimated.size());
  if (estimated.empty()) return error;
  const double scale = Median(truth) / Median(estimated);
  std::vector<double> relative;
  for (std::size_t k = 0; k < estimated.size(); ++k) {
    relative.push_back(std::abs(estimated[k] * scale - truth[k]) / truth[k]);
  }
  error.median_relative = Median(relative);
  return error;
}

// The camera's own path from two starts. Measured: rotation 0.014° / 0.021°, translation
// direction 0.23° / 0.31°, median inverse-depth error 0.65 % / 0.89 %, ready after 8 frames.
// A wrong Jacobian or Schur step gives degrees and tens of percent.
class InitializerOnTrajectory : public ::testing::TestWithParam<int> {};

TEST_P(InitializerOnTrajectory, RecoversRelativePoseAndInverseDepths) {
  const int start = GetParam();
  Initializer initializer;
  const SE3d world_from_first = Room().TrajectoryPose(start);
  const InitializationRun run = RunUntilReady(&initializer, world_from_first, [&](int i) {
    return world_from_first.Inverse() * Room().TrajectoryPose(start + i);
  });
  ASSERT_EQ(run.status, InitializerStatus::kReady) << "after " << run.frames << " frames";
  EXPECT_EQ(initializer.frames_since_snap(), initializer.options().frames_after_snap + 1);

  const InitializerResult result = initializer.Result();
  EXPECT_LT(RotationErrorDeg(result.frame_from_first, run.true_frame_from_first), 0.1);
  EXPECT_LT(
      AngleDeg(result.frame_from_first.translation(), run.true_frame_from_first.translation()),
      1.5);
  const DepthError depth = CompareDepths(result.points, run.first);
  EXPECT_GT(depth.checked, 1000);
  EXPECT_LT(depth.median_relative, 0.02);
}

INSTANTIATE_TEST_SUITE_P(Starts, InitializerOnTrajectory, ::testing::Values(0, 100));

// Pure sideways motion, 1 cm per frame: rotation 0.007°, direction 0.2° measured.
TEST(Initializer, RecoversSidewaysMotion) {
  Initializer initializer;
  const InitializationRun run = RunUntilReady(&initializer, Room().TrajectoryPose(100), [](int i) {
    return SE3d(SO3d(), Vec3d(0.01 * i, 0, 0));
  });
  ASSERT_EQ(run.status, InitializerStatus::kReady);
  const InitializerResult result = initializer.Result();
  EXPECT_LT(RotationErrorDeg(result.frame_from_first, run.true_frame_from_first), 0.1);
  EXPECT_LT(
      AngleDeg(result.frame_from_first.translation(), run.true_frame_from_first.translation()),
      1.5);
  EXPECT_LT(CompareDepths(result.points, run.first).median_relative, 0.02);
}

// The linearization's fixed chunks are added in order, so the thread count never changes a
// result: one thread and four give the same pose and depths bit for bit.
TEST(Initializer, ResultDoesNotDependOnTheThreadCount) {
  auto run_with = [](int threads) {
    InitializerOptions options;
    options.num_threads = threads;
    Initializer initializer(options);
    const SE3d world_from_first = Room().TrajectoryPose(0);
    const InitializationRun run = RunUntilReady(&initializer, world_from_first, [&](int i) {
      return world_from_first.Inverse() * Room().TrajectoryPose(i);
    });
    EXPECT_EQ(run.status, InitializerStatus::kReady);
    return initializer.Result();
  };
  const InitializerResult one = run_with(1);
  const InitializerResult four = run_with(4);
  EXPECT_EQ(one.frame_from_first.matrix(), four.frame_from_first.matrix());
  ASSERT_EQ(one.points.size(), four.points.size());
  for (std::size_t i = 0; i < one.points.size(); ++i) {
    EXPECT_EQ(one.points[i].idepth, four.points[i].idepth) << "point " << i;
  }
}

// Before the snap a frame runs DSO's schedule (iterations_before_snap); once snapped, the
// longer MGSO schedule: the per-level counts of linearizations show which one ran.
TEST(Initializer, RunsDsosScheduleBeforeTheSnap) {
  InitializerOptions options;
  options.iterations_before_snap = {1, 1, 1, 1, 1};
  Initializer initializer(options);
  const SE3d world_from_first = Room().TrajectoryPose(0);
  initializer.SetFirst(Room().View(world_from_first).frame);
  initializer.TrackFrame(*Room().View(Room().TrajectoryPose(1)).frame);  // starts unsnapped
  for (int l = 0; l < initializer.num_levels(); ++l) {
    // One step at most: the first linearization and, at most, one candidate.
    EXPECT_LE(initializer.last_frame_stats().linearizations[l], 2) << "level " << l;
  }
}

// The result's scale convention and its seeded subsampling.
TEST(Initializer, ResultIsNormalizedAndSeeded) {
  Initializer initializer;
  const SE3d world_from_first = Room().TrajectoryPose(0);
  ASSERT_EQ(
      RunUntilReady(&initializer, world_from_first,
                    [&](int i) { return world_from_first.Inverse() * Room().TrajectoryPose(i); })
          .status,
      InitializerStatus::kReady);

  const std::vector<InitialPoint> all = initializer.Points();
  ASSERT_GT(static_cast<int>(all.size()), initializer.options().num_points);
  const InitializerResult a = initializer.Result(1);
  const InitializerResult b = initializer.Result(1);
  const InitializerResult c = initializer.Result(2);
  ASSERT_EQ(static_cast<int>(a.points.size()), initializer.options().num_points);

  double mean = 0;
  for (const InitialPoint& p : a.points) mean += double{p.idepth};
  mean /= static_cast<double>(a.points.size());
  EXPECT_NEAR(mean, 1.0, 1e-4);

  // ρ ← s·ρ with t ← t/s leaves t·ρ unchanged: compare a kept point with its raw self.
  const InitialPoint& kept = a.points.front();
  const auto raw = std::find_if(all.begin(), all.end(), [&](const InitialPoint& p) {
    return p.u == kept.u && p.v == kept.v;
  });
  ASSERT_NE(raw, all.end());
  const double s = double{kept.idepth} / double{raw->idepth};
  EXPECT_NEAR((a.frame_from_first.translation() * s).norm(),
              initializer.frame_from_first().translation().norm(), 1e-4);
  EXPECT_LT(RotationErrorDeg(a.frame_from_first, initializer.frame_from_first()), 1e-9);

  auto pixels = [](const InitializerResult& r) {
    std::set<std::pair<float, float>> set;
    for (const InitialPoint& p : r.points) set.emplace(p.u, p.v);
    return set;
  };
  EXPECT_EQ(pixels(a), pixels(b));
  EXPECT_NE(pixels(a), pixels(c));
}

TEST(Initializer, FailsOnATexturelessFirstFrame) {
  SyntheticView view = Room().View(Room().TrajectoryPose(0));
  ImageF flat(view.frame->pyramid.images[0].width(), view.frame->pyramid.images[0].height());
  flat.Fill(128.0f);
  view.frame->pyramid = BuildFramePyramid(flat, Room().camera());
  Initializer initializer;
  initializer.SetFirst(view.frame);
  EXPECT_EQ(initializer.status(), InitializerStatus::kFailed);
  EXPECT_EQ(initializer.TrackFrame(*view.frame), InitializerStatus::kFailed);
}

TEST(Initializer, FailsOnAFrameOfAnotherScene) {
  const SyntheticScene office("office");
  Initializer initializer;
  initializer.SetFirst(Room().View(Room().TrajectoryPose(0)).frame);
  ASSERT_EQ(initializer.status(), InitializerStatus::kTracking);
  EXPECT_EQ(initializer.TrackFrame(*office.View(office.TrajectoryPose(0)).frame),
            InitializerStatus::kFailed);
  // Reset starts over.
  initializer.Reset(Room().View(Room().TrajectoryPose(0)).frame);
  EXPECT_EQ(initializer.status(), InitializerStatus::kTracking);
}

TEST(Initializer, ValidateNamesTheBadOption) {
  auto rejects = [](auto mutate, const char* name) {
    InitializerOptions options;
    mutate(options);
    try {
      options.Validate();
      ADD_FAILURE() << name << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  rejects([](InitializerOptions& o) { o.point_density = 0; }, "initializer.point_density");
  rejects([](InitializerOptions& o) { o.max_levels = 9; }, "initializer.max_levels");
  rejects([](InitializerOptions& o) { o.iterations.clear(); }, "initializer.iterations");
  rejects([](InitializerOptions& o) { o.min_idepth = 100; }, "initializer.min_idepth");
  rejects([](InitializerOptions& o) { o.regularization_weight = 2; },
          "initializer.regularization_weight");
  EXPECT_NO_THROW(InitializerOptions().Validate());
}

}  // namespace
}  // namespace mgso::odometry
