#include "mgso/densify/extra_points.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/densify/keyframe_densifier.h"
#include "mgso/image/depth_map.h"
#include "mgso/testing/odometry_test_util.h"
#include "mgso/util/error.h"

namespace mgso::densify {
namespace {

using odometry::KeyframePoint;
using odometry::KeyframeView;

using odometry::testing::SyntheticScene;
using odometry::testing::SyntheticView;

constexpr int kExtraWidth = 320;
constexpr int kExtraHeight = 240;

// A window of keyframes at ground-truth poses (frames 0, 6, 12, …) and the frames between.
class ExtraPointsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new SyntheticScene("room", kExtraWidth, kExtraHeight, 300);
    for (int i = 0; i <= 18; ++i) {
      views_.push_back(scene_->View(scene_->TrajectoryPose(i), 1.0f, 0.0f, i));
    }
  }
  static void TearDownTestSuite() {
    delete scene_;
    scene_ = nullptr;
    views_.clear();
  }

  static KeyframeView MakeKeyframe(int id, int frame) {
    return {id, frame, views_[frame].frame, views_[frame].world_from_cam.Inverse(), {}};
  }

  // Relative depth error of a point against the rendered depth; < 0 when not measurable.
  static double DepthError(const SyntheticView& view, float u, float v, float idepth) {
    const int x = static_cast<int>(std::lround(u));
    const int y = static_cast<int>(std::lround(v));
    const float z = view.depth(x, y);
    if (!(z > 0.0f) || OnDepthEdge(view.depth, x, y)) return -1.0;
    return std::abs(1.0 / double{idepth} - double{z}) / double{z};
  }

  static SyntheticScene* scene_;
  static std::vector<SyntheticView> views_;
};

SyntheticScene* ExtraPointsTest::scene_ = nullptr;
std::vector<SyntheticView> ExtraPointsTest::views_;

TEST_F(ExtraPointsTest, TracedAndFittedDepthsMatchGroundTruth) {
  odometry::OdometryOptions odometry;
  odometry.immature_density = 500;
  ExtraPointTracker tracker(ExtraPointOptions{}, odometry);
  std::vector<KeyframeView> window;
  window.push_back(MakeKeyframe(0, 0));
  tracker.Select(window[0], {});
  const int selected = tracker.num_candidates(0);
  // 4 × 500 pixels asked for (the selector lands within ±10 %), nothing excluded.
  EXPECT_GT(selected, 1500);
  EXPECT_LT(selected, 2300);

  for (int frame = 1; frame <= 18; ++frame) {
    const SyntheticView& view = views_[frame];
    tracker.Trace(window, *view.frame, view.world_from_cam.Inverse(), {});
    if (frame % 6 == 0) {
      window.push_back(MakeKeyframe(static_cast<int>(window.size()), frame));
      tracker.FitConverged(window);
      tracker.Select(window.back(), {});
    }
  }
  tracker.Finalize(window, 0);
  const std::vector<ExtraPoint> points = tracker.PointsOf(0);
  const ExtraPointStats& st = tracker.stats();
  std::printf("selected %lld traces %lld fits %lld failed %lld dropped %lld finalized %lld\n",
              static_cast<long long>(st.selected), static_cast<long long>(st.traces),
              static_cast<long long>(st.fits), static_cast<long long>(st.failed_fits),
              static_cast<long long>(st.dropped), static_cast<long long>(st.finalized));
  // Most candidates converge on this textured scene, and their depths are right.
  EXPECT_GT(static_cast<int>(points.size()), selected / 2);
  std::vector<double> errors;
  for (const ExtraPoint& p : points) {
    const double e = DepthError(views_[0], p.u, p.v, p.idepth);
    if (e >= 0.0) errors.push_back(e);
    EXPECT_GT(p.idepth_hessian, odometry.activation.min_hessian);
  }
  ASSERT_GT(errors.size(), points.size() / 2);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.01) << "median relative depth error";
  EXPECT_LT(errors[errors.size() * 9 / 10], 0.05) << "90th percentile";
  EXPECT_GT(tracker.stats().traces, 0);
  EXPECT_EQ(tracker.stats().finalized, static_cast<long long>(points.size()));

  tracker.Forget(0);
  EXPECT_TRUE(tracker.PointsOf(0).empty());
  EXPECT_EQ(tracker.num_candidates(0), 0);
}

TEST_F(ExtraPointsTest, LeavesOutTheTrackingCandidates) {
  odometry::OdometryOptions odometry;
  odometry.immature_density = 400;
  const auto kf = MakeKeyframe(0, 0);
  // The odometry's own candidates, as its selector makes them.
  odometry::PixelSelector tracking_selector(odometry.selection);
  std::vector<Vec2f> tracking;
  for (const auto& pixel : tracking_selector.Select(kf.frame->pyramid, odometry.immature_density)) {
    tracking.emplace_back(static_cast<float>(pixel.x), static_cast<float>(pixel.y));
  }
  ExtraPointTracker with(ExtraPointOptions{}, odometry);
  with.Select(kf, tracking);
  ExtraPointTracker without(ExtraPointOptions{}, odometry);
  without.Select(kf, {});
  // The denser selection holds most tracking pixels; all of them are left out.
  EXPECT_LT(with.num_candidates(0), without.num_candidates(0));
  EXPECT_GT(without.num_candidates(0) - with.num_candidates(0),
            static_cast<int>(tracking.size()) / 3);
}

// Window updates re-send a keyframe's interpolation while its vertices barely change
// (points.interpolation_refresh), re-triangulate when enough changed, and the final event
// always re-triangulates.
TEST_F(ExtraPointsTest, InterpolationIsReusedUntilTheVerticesChange) {
  const auto kf = MakeKeyframe(0, 0);
  std::vector<KeyframePoint> tracked;
  odometry::PixelSelector selector;
  for (const auto& p : selector.Select(kf.frame->pyramid, 800)) {
    const float z = views_[0].depth(p.x, p.y);
    if (!(z > 0.05f) || OnDepthEdge(views_[0].depth, p.x, p.y)) continue;
    KeyframePoint point;
    point.u = static_cast<float>(p.x);
    point.v = static_cast<float>(p.y);
    point.idepth = 1.0f / z;
    tracked.push_back(point);
  }
  PointCloudOptions options;
  options.delaunay.max_edge_px = 200.0;
  KeyframeDensifier densifier(options, odometry::OdometryOptions{});
  auto interpolated = [&](const std::vector<KeyframePoint>& input, bool final) {
    std::vector<KeyframePoint> points = input;
    densifier.AddPoints(kf, final, &points);
    std::vector<float> idepths;
    for (const KeyframePoint& p : points) {
      if (p.source == KeyframePoint::Source::kInterpolated) idepths.push_back(p.idepth);
    }
    return idepths;
  };
  const std::vector<float> first = interpolated(tracked, false);
  ASSERT_FALSE(first.empty());
  // Same pixels, depths 10 % further: the update reuses the cached interpolation ...
  std::vector<KeyframePoint> moved = tracked;
  for (KeyframePoint& p : moved) p.idepth /= 1.1f;
  EXPECT_EQ(interpolated(moved, false), first);
  // ... the final event does not.
  const std::vector<float> final_depths = interpolated(moved, true);
  ASSERT_EQ(final_depths.size(), first.size());
  EXPECT_NEAR(final_depths[0], first[0] / 1.1f, 1e-4f * first[0]);
  // Dropping a fifth of the vertices (more than the 10 % refresh fraction) re-triangulates.
  std::vector<KeyframePoint> fewer(moved.begin(), moved.begin() + moved.size() * 4 / 5);
  EXPECT_NE(interpolated(fewer, false), first);
}

TEST(ExtraPointOptionsTest, ValidateNamesTheBadOption) {
  ExtraPointOptions options;
  options.density_factor = 0.0;
  try {
    options.Validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "option points.extra.density_factor");
  }
  options = {};
  options.min_inliers = 0;
  EXPECT_THROW(options.Validate(), InputError);
  PointCloudOptions cloud;
  cloud.mode = "dense";
  try {
    cloud.Validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "option points.mode");
  }
  cloud = {};
  cloud.keep_fraction = 0.0;
  EXPECT_THROW(cloud.Validate(), InputError);
  cloud.keep_fraction = 1.5;
  EXPECT_THROW(cloud.Validate(), InputError);
}

// The densifier's modes on one keyframe with known tracked points (true depth).
TEST_F(ExtraPointsTest, ModesAddSourcesAndKeepFractionIsStable) {
  const auto kf = MakeKeyframe(0, 0);
  std::vector<KeyframePoint> tracked;
  odometry::PixelSelector selector;
  for (const auto& p : selector.Select(kf.frame->pyramid, 800)) {
    const float z = views_[0].depth(p.x, p.y);
    if (!(z > 0.05f) || OnDepthEdge(views_[0].depth, p.x, p.y)) continue;
    KeyframePoint point;
    point.u = static_cast<float>(p.x);
    point.v = static_cast<float>(p.y);
    point.idepth = 1.0f / z;
    tracked.push_back(point);
  }
  const std::vector<KeyframeView> window = {kf};
  auto points_in = [&](const std::string& mode, double keep) {
    PointCloudOptions options;
    options.mode = mode;
    options.keep_fraction = keep;
    options.delaunay.max_edge_px = 200.0;  // 320×240
    KeyframeDensifier densifier(options, odometry::OdometryOptions{});
    densifier.OnKeyframe(window, {});
    std::vector<KeyframePoint> points = tracked;
    densifier.AddPoints(kf, /*final=*/true, &points);
    return points;
  };
  auto count = [](const std::vector<KeyframePoint>& points, KeyframePoint::Source source) {
    return std::count_if(points.begin(), points.end(),
                         [&](const KeyframePoint& p) { return p.source == source; });
  };
  const auto dso = points_in("dso", 1.0);
  const auto extra = points_in("extra", 1.0);
  const auto full = points_in("full", 1.0);
  EXPECT_EQ(dso.size(), tracked.size());
  // No trace has run: the candidates have no fitted depth yet, so "extra" adds nothing.
  EXPECT_EQ(count(extra, KeyframePoint::Source::kExtra), 0);
  const auto interpolated = count(full, KeyframePoint::Source::kInterpolated);
  EXPECT_GT(interpolated, static_cast<long>(tracked.size()) / 4);
  for (const KeyframePoint& p : full) {
    if (p.source != KeyframePoint::Source::kInterpolated) continue;
    EXPECT_GT(p.confidence, 0.0f);
    EXPECT_LE(p.confidence, 1.0f);
    EXPECT_GT(p.idepth, 0.0f);
  }

  const auto half = points_in("full", 0.5);
  const double ratio = static_cast<double>(half.size()) / static_cast<double>(full.size());
  EXPECT_NEAR(ratio, 0.5, 0.05);
  // The same pixels are kept whenever the same points are emitted.
  std::set<std::pair<float, float>> kept;
  for (const KeyframePoint& p : half) kept.insert({p.u, p.v});
  for (const KeyframePoint& p : points_in("full", 0.5)) {
    EXPECT_TRUE(kept.contains({p.u, p.v}));
  }
}

}  // namespace
}  // namespace mgso::densify
