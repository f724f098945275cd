#include "mgso/odometry/front_end/coarse_tracker.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "mgso/image/bilinear.h"
#include "mgso/odometry/front_end/motion_hypotheses.h"
#include "mgso/odometry/front_end/pixel_selector.h"
#include "mgso/testing/numeric_diff.h"
#include "mgso/testing/odometry_test_util.h"

namespace mgso::odometry {
namespace {

using testing::RotationErrorDeg;
using testing::SyntheticScene;
using testing::SyntheticView;

// A view of the room with depths from 1 to 5 m (table, chairs, walls), so that translation
// is well observable against rotation.
constexpr int kReferenceFrame = 150;

// The points of a keyframe: DSO's selection at its window density (2000).
std::vector<Eigen::Vector2i> ReferencePixels(const FramePyramid& pyramid, int target = 2000) {
  PixelSelector selector;
  std::vector<Eigen::Vector2i> pixels;
  for (const SelectedPixel& p : selector.Select(pyramid, target)) pixels.emplace_back(p.x, p.y);
  return pixels;
}

class CoarseTrackerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    room_ = new SyntheticScene("room");
    office_ = new SyntheticScene("office");
  }
  static void TearDownTestSuite() {
    delete room_;
    delete office_;
  }

  static SE3d Motion(double tx, double ty, double tz, double wx, double wy, double wz) {
    Vec6d xi;
    xi << tx, ty, tz, wx, wy, wz;
    return SE3d(SO3d::Exp(xi.tail<3>()), xi.head<3>());
  }

  static SyntheticScene* room_;
  static SyntheticScene* office_;
};
SyntheticScene* CoarseTrackerTest::room_ = nullptr;
SyntheticScene* CoarseTrackerTest::office_ = nullptr;

// Size of a motion as the displacement of a scene point at the median depth: translation
// plus rotation angle × depth (so that pure rotations have a size too).
double MotionSize(const SE3d& motion, double median_depth) {
  return motion.translation().norm() + motion.rotation().Log().norm() * median_depth;
}

double MedianDepth(const SyntheticView& view) {
  std::vector<float> depths;
  for (std::size_t i = 0; i < view.depth.num_values(); i += 17) {
    if (view.depth.data()[i] > 0) depths.push_back(view.depth.data()[i]);
  }
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  return depths[depths.size() / 2];
}

TEST_F(CoarseTrackerTest, RecoversRelativePoseAtThirtyFpsMotions) {
  const SyntheticView ref = room_->View(room_->TrajectoryPose(kReferenceFrame));
  CoarseTracker tracker(CoarseTrackerOptions{}, PhotometricMode::kFree);
  const auto points = testing::PointsWithTrueDepth(ref, ReferencePixels(ref.frame->pyramid));
  ASSERT_GT(points.size(), 1500u);
  tracker.SetReference(ref.frame, {}, points);
  const double median_depth = MedianDepth(ref);

  // Motions of the size DSO tracks between consecutive frames at 30 fps (a few cm, ~1-2°),
  // each started from "no motion".
  const std::vector<SE3d> motions = {Motion(0.03, 0, 0, 0, 0, 0), Motion(0, 0, 0.05, 0, 0, 0),
                                     Motion(0, 0, 0, 0, 0.03, 0), Motion(0, 0, 0, 0.02, 0, 0.02),
                                     Motion(0.015, -0.01, 0.02, 0.01, -0.015, 0.005)};
  for (const SE3d& ref_from_frame : motions) {
    const SyntheticView view = room_->View(ref.world_from_cam * ref_from_frame);
    const SE3d truth = ref_from_frame.Inverse();  // frame_from_ref
    const FrameTrackResult result =
        TrackWithHypotheses(tracker, *view.frame, {SE3d()}, {}, UnknownLevelResiduals());
    ASSERT_FALSE(result.lost);
    const SE3d& estimate = result.best.frame_from_ref;
    const double size = MotionSize(truth, median_depth);
    const double t_error = (estimate.translation() - truth.translation()).norm();
    EXPECT_LT(t_error, 0.01 * size) << "motion size " << size << " m";
    EXPECT_LT(RotationErrorDeg(estimate, truth), 0.05) << "motion size " << size << " m";
    EXPECT_GT(result.best.inlier_fraction, 0.95);
    EXPECT_GT(result.best.rmse[0], 0.1);
    EXPECT_LT(result.best.rmse[0], 5.0);
  }
}

TEST_F(CoarseTrackerTest, RecoversBrightnessChange) {
  const SyntheticView ref = room_->View(room_->TrajectoryPose(kReferenceFrame));
  CoarseTracker tracker(CoarseTrackerOptions{}, PhotometricMode::kFree);
  tracker.SetReference(ref.frame, {},
                       testing::PointsWithTrueDepth(ref, ReferencePixels(ref.frame->pyramid)));
  const float gain = 1.25f;
  const float offset = -12.0f;
  // Without motion every point lands on a pixel centre and (a, b) are exactly identifiable.
  {
    const SyntheticView view = room_->View(ref.world_from_cam, gain, offset);
    const FrameTrackResult result =
        TrackWithHypotheses(tracker, *view.frame, {SE3d()}, {}, UnknownLevelResiduals());
    ASSERT_FALSE(result.lost);
    const Vec2d relative = RelativeBrightness(1.0, 1.0, {}, result.best.brightness);
    EXPECT_NEAR(relative[0], gain, 0.01 * double{gain});
    EXPECT_NEAR(relative[1], offset, 0.01 * std::abs(double{offset}));
    EXPECT_LT(result.best.frame_from_ref.translation().norm(), 1e-4);
  }
  // With motion the target is sampled between pixels, and bilinear interpolation lowers the
  // contrast of fine texture: the estimated gain comes out 1-3 % low, with b compensating
  // (a·I + b stays within ~2 levels over the intensity range). The pose is unaffected.
  {
    const SE3d ref_from_frame = Motion(0.01, 0, 0.02, 0, 0.01, 0);
    const SyntheticView view = room_->View(ref.world_from_cam * ref_from_frame, gain, offset);
    const FrameTrackResult result =
        TrackWithHypotheses(tracker, *view.frame, {SE3d()}, {}, UnknownLevelResiduals());
    ASSERT_FALSE(result.lost);
    const Vec2d relative = RelativeBrightness(1.0, 1.0, {}, result.best.brightness);
    EXPECT_NEAR(relative[0], gain, 0.03 * double{gain});
    for (const double intensity : {30.0, 128.0, 220.0}) {
      EXPECT_NEAR(relative[0] * intensity + relative[1], double{gain} * intensity + double{offset},
                  3.0);
    }
    const SE3d truth = ref_from_frame.Inverse();
    EXPECT_LT((result.best.frame_from_ref.translation() - truth.translation()).norm(),
              0.01 * MotionSize(truth, MedianDepth(ref)));
  }
}

// 30 % of the points get a gross depth error (a random depth in the scene's range). The
// Huber weights and the saturation cutoff keep the pose close; a plain least-squares
// tracker on the same data is several times worse.
TEST_F(CoarseTrackerTest, HuberWeightingToleratesCorruptedDepths) {
  const SyntheticView ref = room_->View(room_->TrajectoryPose(kReferenceFrame));
  auto points = testing::PointsWithTrueDepth(ref, ReferencePixels(ref.frame->pyramid));
  testing::CorruptDepths(points, 0.3, 7);
  const SE3d ref_from_frame = Motion(0.006, 0.003, 0.035, 0.004, 0.006, 0.002);
  const SyntheticView view = room_->View(ref.world_from_cam * ref_from_frame);
  const SE3d truth = ref_from_frame.Inverse();
  const double size = MotionSize(truth, MedianDepth(ref));

  auto track = [&](const CoarseTrackerOptions& options) {
    CoarseTracker tracker(options, PhotometricMode::kFree);
    tracker.SetReference(ref.frame, {}, points);
    return TrackWithHypotheses(tracker, *view.frame, {SE3d()}, {}, UnknownLevelResiduals());
  };
  const FrameTrackResult robust = track(CoarseTrackerOptions{});
  ASSERT_FALSE(robust.lost);
  const double robust_error =
      (robust.best.frame_from_ref.translation() - truth.translation()).norm();
  EXPECT_LT(robust_error, 0.1 * size);
  EXPECT_LT(RotationErrorDeg(robust.best.frame_from_ref, truth), 0.2);

  CoarseTrackerOptions least_squares;
  least_squares.huber = 1e6;
  least_squares.cutoff = 1e7;
  least_squares.min_inlier_fraction = 0.0;
  const FrameTrackResult plain = track(least_squares);
  const double plain_error =
      plain.lost ? std::numeric_limits<double>::infinity()
                 : (plain.best.frame_from_ref.translation() - truth.translation()).norm();
  EXPECT_GT(plain_error, 2.0 * robust_error);
}

// A frame of a different scene must not be tracked: every hypothesis fails (inconsistent
// brightness or too few inliers) and the result is "lost", while the genuine next frame
// of the sequence tracks.
TEST_F(CoarseTrackerTest, SceneSwapIsLost) {
  const SyntheticView ref = room_->View(room_->TrajectoryPose(kReferenceFrame));
  CoarseTracker tracker(CoarseTrackerOptions{}, PhotometricMode::kFree);
  tracker.SetReference(ref.frame, {},
                       testing::PointsWithTrueDepth(ref, ReferencePixels(ref.frame->pyramid)));
  const auto hypotheses = MakeMotionHypotheses(SE3d(), SE3d(), Motion(0.01, 0, 0, 0, 0, 0));
  for (const int other_frame : {0, 100, 200}) {
    const SyntheticView other = office_->View(office_->TrajectoryPose(other_frame));
    const FrameTrackResult result =
        TrackWithHypotheses(tracker, *other.frame, hypotheses, {}, UnknownLevelResiduals());
    EXPECT_TRUE(result.lost) << "office frame " << other_frame;
    EXPECT_EQ(result.hypotheses_tried, static_cast<int>(hypotheses.size()));
  }
  const SyntheticView next = room_->View(room_->TrajectoryPose(kReferenceFrame + 1));
  EXPECT_FALSE(
      TrackWithHypotheses(tracker, *next.frame, hypotheses, {}, UnknownLevelResiduals()).lost);

  // A single attempt says why it is not good: against a tight RMSE bound the first level
  // aborts; the same frame without a bound is good.
  const SyntheticView office = office_->View(office_->TrajectoryPose(100));
  LevelResiduals tight;
  tight.fill(0.5);
  const CoarseTrackAttempt aborted = tracker.Track(*office.frame, SE3d(), {}, tight);
  EXPECT_FALSE(aborted.good);
  EXPECT_EQ(aborted.failure, CoarseTrackFailure::kRmseAbort)
      << CoarseTrackFailureName(aborted.failure);
  const CoarseTrackAttempt good = tracker.Track(*next.frame, SE3d(), {}, UnknownLevelResiduals());
  EXPECT_TRUE(good.good);
  EXPECT_EQ(good.failure, CoarseTrackFailure::kNone);
}

// The residual of a smooth analytic image, where the central-difference gradients the
// Jacobian uses equal the image's derivative up to O(h²).
TEST(CoarseTrackerJacobian, MatchesFiniteDifferences) {
  const int w = 320;
  const int h = 240;
  const PinholeCamera camera{w, h, 260.0, 255.0, 159.5, 119.5};
  auto ref = std::make_shared<PreparedFrame>();
  ref->pyramid = BuildFramePyramid(testing::SmoothTestImage(w, h, 0.0), camera);
  ref->exposure = 2.0;
  PreparedFrame frame;
  frame.pyramid = BuildFramePyramid(testing::SmoothTestImage(w, h, 0.4), camera);
  frame.exposure = 3.0;
  std::vector<ReferencePoint> points;
  for (int i = 0; i < 40; ++i) {
    points.push_back({40.0f + 6.0f * i, 30.0f + 4.5f * i, 0.3f + 0.02f * i, 1.0f});
  }
  const AffineBrightness ref_brightness{0.1, 5.0};
  CoarseTracker tracker(CoarseTrackerOptions{}, PhotometricMode::kFree);
  tracker.SetReference(ref, ref_brightness, points);
  const SE3d pose = SE3d(SO3d::Exp(Vec3d(0.01, -0.02, 0.015)), Vec3d(0.05, -0.03, 0.1));
  const AffineBrightness brightness{0.05, -3.0};

  int checked = 0;
  // The geometric part (where the point lands) is exact, at every level.
  for (int level = 0; level < 3; ++level) {
    for (int i = 0; i < tracker.reference_levels()[level].size(); i += 5) {
      CoarseTracker::PointLinearization lin;
      if (!tracker.LinearizePoint(frame, level, i, pose, brightness, &lin)) continue;
      auto pixel = [&](const Eigen::VectorXd& x) {
        CoarseTracker::PointLinearization l;
        EXPECT_TRUE(tracker.LinearizePoint(frame, level, i, SE3d::Exp(x) * pose, brightness, &l));
        return Eigen::VectorXd(l.pixel);
      };
      const Eigen::MatrixXd numeric =
          mgso::testing::NumericJacobian(pixel, Eigen::VectorXd::Zero(6));
      EXPECT_LT((numeric - lin.d_pixel_d_pose).norm(), 1e-5 * (1 + lin.d_pixel_d_pose.norm()))
          << "level " << level << "\nnumeric\n"
          << numeric << "\nanalytic\n"
          << lin.d_pixel_d_pose;
      // And the residual's pose columns are the image gradient through it.
      float sample[3];
      SampleBilinear(frame.pyramid.images[level], static_cast<float>(lin.pixel.x()),
                     static_cast<float>(lin.pixel.y()), sample);
      const Eigen::Matrix<double, 1, 6> chained =
          Eigen::RowVector2d(sample[1], sample[2]) * lin.d_pixel_d_pose;
      EXPECT_LT((chained.transpose() - lin.jacobian.head<6>().cast<double>()).norm(),
                1e-4 * (1 + chained.norm()));
      ++checked;
    }
  }
  // The whole residual at level 0, where the smooth image's interpolated central-difference
  // gradient equals the slope of the bilinear surface to ~1 %.
  for (int level = 0; level < 1; ++level) {
    for (int i = 0; i < tracker.reference_levels()[level].size(); i += 7) {
      CoarseTracker::PointLinearization lin;
      if (!tracker.LinearizePoint(frame, level, i, pose, brightness, &lin)) continue;
      auto residual = [&](const Eigen::VectorXd& x) {
        const SE3d perturbed = SE3d::Exp(x.head<6>()) * pose;
        AffineBrightness b = brightness;
        b.a += x[6];
        b.b += x[7];
        CoarseTracker::PointLinearization l;
        EXPECT_TRUE(tracker.LinearizePoint(frame, level, i, perturbed, b, &l));
        return Eigen::VectorXd::Constant(1, l.residual);
      };
      const Eigen::MatrixXd numeric =
          mgso::testing::NumericJacobian(residual, Eigen::VectorXd::Zero(8), 1e-4);
      const Eigen::VectorXd analytic = lin.jacobian.cast<double>();
      const double scale = std::max(1.0, analytic.norm());
      EXPECT_LT((numeric.row(0).transpose() - analytic).norm(), 0.03 * scale)
          << "level " << level << " point " << i << "\nnumeric  " << numeric << "\nanalytic "
          << analytic.transpose();
      ++checked;
    }
  }
  EXPECT_GT(checked, 5);
}

TEST(ReferenceDepth, SplatsPropagatesAndDilates) {
  const PinholeCamera camera{64, 48, 50, 50, 31.5, 23.5};
  ImageF image(64, 48, 100.0f);
  const FramePyramid pyramid = BuildFramePyramid(image, camera, 3);
  // Two points in one level-1 pixel, weighted 1 and 3: the level-1 value is their weighted
  // mean 0.5·1/4 + 1.0·3/4.
  const std::vector<ReferencePoint> points = {{20.2f, 20.4f, 0.5f, 1.0f},
                                              {21.0f, 21.0f, 1.0f, 3.0f}};
  const auto levels = BuildReferenceDepth(pyramid, points, /*robust=*/false);
  ASSERT_EQ(levels.size(), 3u);
  auto find = [](const ReferenceLevel& level, int x, int y) {
    for (int i = 0; i < level.size(); ++i)
      if (level.u[i] == x && level.v[i] == y) return level.idepth[i];
    return -1.0f;
  };
  EXPECT_FLOAT_EQ(find(levels[0], 20, 20), 0.5f);  // nearest pixel of (20.2, 20.4)
  EXPECT_FLOAT_EQ(find(levels[0], 21, 21), 1.0f);
  // Level 0 dilates diagonally: (21, 19) touches (20, 20) only.
  EXPECT_FLOAT_EQ(find(levels[0], 21, 19), 0.5f);
  EXPECT_FLOAT_EQ(find(levels[0], 21, 20), -1.0f);  // a 4-neighbour of both, not diagonal: empty
  EXPECT_FLOAT_EQ(find(levels[1], 10, 10), 0.875f);
  EXPECT_FLOAT_EQ(find(levels[1], 11, 11), 0.875f);  // diagonal dilation at level 1
  // Level 2 (pixel 5,5) dilates to its 4-neighbours.
  EXPECT_FLOAT_EQ(find(levels[2], 5, 5), 0.875f);
  EXPECT_FLOAT_EQ(find(levels[2], 6, 5), 0.875f);
  EXPECT_FLOAT_EQ(find(levels[2], 6, 6), -1.0f);
}

}  // namespace
}  // namespace mgso::odometry
