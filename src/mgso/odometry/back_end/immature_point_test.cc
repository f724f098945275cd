#include "mgso/odometry/back_end/immature_point.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/odometry/front_end/pixel_selector.h"
#include "mgso/testing/odometry_test_util.h"

namespace mgso::odometry {
namespace {

using testing::SyntheticScene;
using testing::SyntheticView;

// A room view with depths from 1 to 5 m (the coarse tracker's reference frame).
constexpr int kHostFrame = 150;
constexpr int kNumTargets = 5;
// The target with a brightness change (gain, offset), to exercise (a_ht, b_ht).
constexpr int kBrightTarget = 2;
constexpr float kGain = 1.15f;
constexpr float kOffset = -8.0f;

SE3d Motion(double tx, double ty, double tz, double wx, double wy, double wz) {
  return SE3d(SO3d::Exp(Vec3d(wx, wy, wz)), Vec3d(tx, ty, tz));
}

// Target i (0-based) moved (i + 1) cm along a mostly sideways direction, with a rotation that
// grows with it (0.29° per cm): host_from_target.
SE3d TargetMotion(int i) {
  const double s = i + 1;
  const Vec3d direction = Vec3d(1.0, 0.4, 0.3).normalized();
  const Vec3d t = 0.01 * s * direction;
  return Motion(t.x(), t.y(), t.z(), 0.002 * s, -0.004 * s, 0.001 * s);
}

double Median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// A point of the host with its true inverse depth.
struct Candidate {
  ImmaturePoint point;
  float true_idepth;

  double RelativeError(double idepth) const {
    return std::abs(idepth - static_cast<double>(true_idepth)) / static_cast<double>(true_idepth);
  }
  double Midpoint() const {
    return 0.5 * static_cast<double>(point.idepth_min() + point.idepth_max());
  }
};

class ImmaturePointTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    room_ = new SyntheticScene("room");
    host_ = new SyntheticView(room_->View(room_->TrajectoryPose(kHostFrame)));
    targets_ = new std::vector<SyntheticView>;
    for (int i = 0; i < kNumTargets; ++i) {
      const float gain = i == kBrightTarget ? kGain : 1.0f;
      const float offset = i == kBrightTarget ? kOffset : 0.0f;
      targets_->push_back(room_->View(host_->world_from_cam * TargetMotion(i), gain, offset));
    }
    PixelSelector selector;
    pixels_ = new std::vector<SelectedPixel>(selector.Select(host_->frame->pyramid, 1500));
  }
  static void TearDownTestSuite() {
    delete room_;
    delete host_;
    delete targets_;
    delete pixels_;
  }

  static const FramePyramid& host() { return host_->frame->pyramid; }
  static const FramePyramid& target(int i) { return (*targets_)[i].frame->pyramid; }
  static const PinholeCamera& camera() { return host().cameras[0]; }

  static HostToTarget Pair(int i) {
    const Vec2d brightness = i == kBrightTarget ? Vec2d(kGain, kOffset) : Vec2d(1.0, 0.0);
    return HostToTarget::Make(TargetMotion(i).Inverse(), camera(), brightness);
  }

  // Selected pixels with a valid true depth away from occlusion edges.
  static std::vector<Candidate> Candidates() {
    std::vector<Candidate> out;
    for (const SelectedPixel& p : *pixels_) {
      const float z = host_->depth(p.x, p.y);
      if (!(z > 0.05f) || testing::OnDepthEdge(host_->depth, p.x, p.y)) continue;
      ImmaturePoint point(host(), p);
      if (point.valid()) out.push_back({point, 1.0f / z});
    }
    return out;
  }

  static SyntheticScene* room_;
  static SyntheticView* host_;
  static std::vector<SyntheticView>* targets_;
  static std::vector<SelectedPixel>* pixels_;
};
SyntheticScene* ImmaturePointTest::room_ = nullptr;
SyntheticView* ImmaturePointTest::host_ = nullptr;
std::vector<SyntheticView>* ImmaturePointTest::targets_ = nullptr;
std::vector<SelectedPixel>* ImmaturePointTest::pixels_ = nullptr;

TEST_F(ImmaturePointTest, ConstructorReadsPattern) {
  const ImageGradF& image = host().images[0];
  const SelectedPixel pixel = (*pixels_)[pixels_->size() / 2];
  const ImmaturePoint point(host(), pixel);
  ASSERT_TRUE(point.valid());
  EXPECT_EQ(point.last_status(), TraceStatus::kUninitialized);
  EXPECT_EQ(point.idepth_min(), 0.0f);
  EXPECT_FALSE(point.bounded());
  EXPECT_EQ(point.energy_threshold(), kPatternOutlierEnergy);
  Eigen::Matrix2f tensor = Eigen::Matrix2f::Zero();
  for (int k = 0; k < kPatternSize; ++k) {
    const int x = pixel.x + kResidualPattern[k][0];
    const int y = pixel.y + kResidualPattern[k][1];
    EXPECT_EQ(point.color()[k], image(x, y, 0));
    const Eigen::Vector2f g(image(x, y, 1), image(x, y, 2));
    EXPECT_FLOAT_EQ(point.weights()[k], GradientWeight(g.squaredNorm()));
    tensor += g * g.transpose();
  }
  EXPECT_TRUE(point.gradient_tensor().isApprox(tensor));
  // The pattern reaches 2 px from the centre.
  EXPECT_FALSE(ImmaturePoint(host(), {1, 100, 1}).valid());
  EXPECT_FALSE(ImmaturePoint(host(), {100, image.height() - 2, 1}).valid());
  EXPECT_TRUE(ImmaturePoint(host(), {2, 2, 1}).valid());
}

// Tracing into 1–5 cm targets brackets the true depth and narrows the interval each time.
TEST_F(ImmaturePointTest, TraceBracketsTrueDepth) {
  std::vector<Candidate> candidates = Candidates();
  ASSERT_GT(candidates.size(), 1000u);
  std::vector<HostToTarget> pairs;
  for (int i = 0; i < kNumTargets; ++i) pairs.push_back(Pair(i));

  // Per point, each GOOD trace after an earlier GOOD one should narrow the interval (the
  // baseline grows from target to target); SKIPPED and BADCONDITION keep it.
  int shrink_pairs = 0;
  int shrunk = 0;
  std::map<TraceStatus, int> final_counts;
  // Per trace: relative widths of the points whose last trace was GOOD, and of all points
  // with an interval that are still in play.
  std::vector<std::vector<double>> good_widths(kNumTargets);
  std::vector<std::vector<double>> widths(kNumTargets);
  const auto in_play = [](const ImmaturePoint& p) {
    return p.bounded() && p.last_status() != TraceStatus::kOob &&
           p.last_status() != TraceStatus::kOutlier;
  };
  double seconds = 0.0;
  for (int i = 0; i < kNumTargets; ++i) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<float> before(candidates.size());
    for (std::size_t j = 0; j < candidates.size(); ++j) {
      ImmaturePoint& p = candidates[j].point;
      before[j] = p.last_status() == TraceStatus::kGood ? p.idepth_max() - p.idepth_min()
                                                        : std::numeric_limits<float>::quiet_NaN();
      p.TraceOn(target(i), pairs[i]);
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (std::size_t j = 0; j < candidates.size(); ++j) {
      const Candidate& c = candidates[j];
      if (!in_play(c.point)) continue;
      const float width = c.point.idepth_max() - c.point.idepth_min();
      const double relative = static_cast<double>(width / c.true_idepth);
      widths[i].push_back(relative);
      if (c.point.last_status() != TraceStatus::kGood) continue;
      good_widths[i].push_back(relative);
      if (std::isfinite(before[j])) {
        ++shrink_pairs;
        shrunk += width < before[j] ? 1 : 0;
      }
    }
  }
  for (const Candidate& c : candidates) ++final_counts[c.point.last_status()];

  // The interval after the last trace, for the points whose last trace was GOOD and for all
  // points still in play (mostly GOOD or SKIPPED).
  int good = 0;
  int good_bracketed = 0;
  int traced = 0;
  int bracketed = 0;
  std::vector<double> midpoint_errors;
  for (const Candidate& c : candidates) {
    if (!in_play(c.point)) continue;
    const bool inside =
        c.true_idepth >= c.point.idepth_min() && c.true_idepth <= c.point.idepth_max();
    ++traced;
    bracketed += inside;
    if (c.point.last_status() == TraceStatus::kGood) {
      ++good;
      good_bracketed += inside;
    }
    midpoint_errors.push_back(c.RelativeError(c.Midpoint()));
  }
  std::printf("  %zu points, %.2f us per trace; final status:", candidates.size(),
              1e6 * seconds / static_cast<double>(candidates.size() * kNumTargets));
  for (const auto& [status, count] : final_counts) {
    std::printf(" %s %d", TraceStatusName(status), count);
  }
  std::printf("\n  median relative interval width per trace, GOOD:");
  for (int i = 0; i < kNumTargets; ++i) std::printf(" %.4f", Median(good_widths[i]));
  std::printf("; all in play:");
  for (int i = 0; i < kNumTargets; ++i) std::printf(" %.4f", Median(widths[i]));
  std::printf(
      "\n  bracketed: GOOD %d/%d, all in play %d/%d; shrinking %d/%d; median midpoint error "
      "%.4f\n",
      good_bracketed, good, bracketed, traced, shrunk, shrink_pairs, Median(midpoint_errors));

  ASSERT_GT(good, 300);
  ASSERT_GT(traced, static_cast<int>(0.8 * static_cast<double>(candidates.size())));
  EXPECT_GE(good_bracketed, 0.9 * good);
  EXPECT_GE(bracketed, 0.9 * traced);
  EXPECT_GE(shrunk, 0.9 * shrink_pairs);
  for (int i = 1; i < kNumTargets; ++i) EXPECT_LT(Median(widths[i]), Median(widths[i - 1]));
  EXPECT_LT(Median(midpoint_errors), 0.05);
}

TEST_F(ImmaturePointTest, MotionOutOfViewIsOobForGood) {
  std::vector<Candidate> candidates = Candidates();
  // A 75° turn takes every pixel of the 65° field of view out of the image (the image is
  // not read before the bounds checks).
  const HostToTarget away =
      HostToTarget::Make(Motion(0.01, 0, 0, 0, 75.0 * std::numbers::pi / 180.0, 0), camera());
  int oob = 0;
  int stays_oob = 0;
  for (Candidate& c : candidates) {
    oob += c.point.TraceOn(host(), away) == TraceStatus::kOob;
    // Final: a good target afterwards does not revive it.
    stays_oob += c.point.TraceOn(target(0), Pair(0)) == TraceStatus::kOob;
    EXPECT_EQ(c.point.last_trace_uv(), Eigen::Vector2f(-1, -1));
  }
  EXPECT_EQ(oob, static_cast<int>(candidates.size()));
  EXPECT_EQ(stays_oob, static_cast<int>(candidates.size()));

  // A point near the right border pushed out by a sideways motion of its projection.
  ImmaturePoint edge(host(), {camera().width - 8, camera().height / 2, 1});
  ASSERT_TRUE(edge.valid());
  const HostToTarget shift = HostToTarget::Make(Motion(0, 0, 0, 0, 0.02, 0), camera());
  EXPECT_EQ(edge.TraceOn(host(), shift), TraceStatus::kOob);
}

TEST_F(ImmaturePointTest, TinySegmentIsSkipped) {
  std::vector<Candidate> candidates = Candidates();
  // A 2 mm baseline after a 5 cm one: the interval projects to a fraction of a pixel.
  const Vec3d t = 0.002 * Vec3d(1.0, 0.4, 0.3).normalized();
  const HostToTarget tiny =
      HostToTarget::Make(Motion(t.x(), t.y(), t.z(), 0, 0, 0).Inverse(), camera());
  int good = 0;
  int skipped = 0;
  for (Candidate& c : candidates) {
    if (c.point.TraceOn(target(kNumTargets - 1), Pair(kNumTargets - 1)) != TraceStatus::kGood) {
      continue;
    }
    ++good;
    const float min = c.point.idepth_min();
    const float max = c.point.idepth_max();
    if (c.point.TraceOn(host(), tiny) == TraceStatus::kSkipped) {
      ++skipped;
      EXPECT_EQ(c.point.idepth_min(), min);
      EXPECT_EQ(c.point.idepth_max(), max);
      EXPECT_LT(c.point.last_trace_pixel_interval(), 1.5f);
    }
  }
  ASSERT_GT(good, 500);
  EXPECT_EQ(skipped, good);
}

// Horizontal stripes (period 12 px) moved down by `shift` pixels: the gradient is vertical
// everywhere, so a horizontal epipolar line (sideways motion) cannot locate a point. A
// fronto-parallel plane of stripes at inverse depth ρ seen after a vertical translation t_y
// (target_from_host) moves by f·t_y·ρ pixels.
FramePyramid Stripes(const PinholeCamera& camera, double shift = 0.0) {
  ImageF image(camera.width, camera.height);
  for (int y = 0; y < camera.height; ++y) {
    const float value =
        128.0f + 60.0f * static_cast<float>(std::sin(2.0 * std::numbers::pi * (y - shift) / 12.0));
    for (int x = 0; x < camera.width; ++x) image(x, y) = value;
  }
  return BuildFramePyramid(image, camera);
}

TEST_F(ImmaturePointTest, GradientAcrossTheLineIsBadCondition) {
  const FramePyramid stripes = Stripes(camera());
  // The stripes look the same from anywhere along x: a consistent (planar) scene.
  const HostToTarget sideways = HostToTarget::Make(Motion(-0.05, 0, 0, 0, 0, 0), camera());
  ImmaturePoint point(stripes, {300, 243, 1});  // on a slope of the sine
  ASSERT_TRUE(point.valid());
  EXPECT_GT(point.gradient_tensor()(1, 1), 1000.0f);
  EXPECT_EQ(point.gradient_tensor()(0, 0), 0.0f);
  // Unbounded: searched, the error bound capped at 10 px, so the interval stays wide.
  EXPECT_EQ(point.TraceOn(stripes, sideways), TraceStatus::kGood);
  EXPECT_FLOAT_EQ(point.last_trace_pixel_interval(), 20.0f);
  const float min = point.idepth_min();
  const float max = point.idepth_max();
  // Bounded: the error bound exceeds half the segment.
  EXPECT_EQ(point.TraceOn(stripes, sideways), TraceStatus::kBadCondition);
  EXPECT_EQ(point.idepth_min(), min);
  EXPECT_EQ(point.idepth_max(), max);

  // Pure rotation has no epipolar line (MGSO: kBadCondition, DSO: kOob).
  ImmaturePoint unbounded(stripes, {300, 243, 1});
  EXPECT_EQ(unbounded.TraceOn(stripes, HostToTarget::Make(Motion(0, 0, 0, 0, 0.01, 0), camera())),
            TraceStatus::kBadCondition);
  EXPECT_FALSE(unbounded.bounded());
}

TEST_F(ImmaturePointTest, OtherSceneIsOutlierThenOob) {
  std::vector<Candidate> candidates = Candidates();
  // Target 0's geometry, but the image is the host mirrored left-right: unrelated content.
  const ImageGradF& image = host().images[0];
  ImageF mirrored(image.width(), image.height());
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) mirrored(x, y) = image(image.width() - 1 - x, y, 0);
  }
  const FramePyramid other = BuildFramePyramid(mirrored, camera());
  int outliers = 0;
  int oob_after_two = 0;
  for (Candidate& c : candidates) {
    const float min = c.point.idepth_min();
    if (c.point.TraceOn(other, Pair(0)) != TraceStatus::kOutlier) continue;
    ++outliers;
    EXPECT_EQ(c.point.idepth_min(), min);
    EXPECT_FALSE(c.point.bounded());
    oob_after_two += c.point.TraceOn(other, Pair(0)) == TraceStatus::kOob;
  }
  std::printf("  %d of %zu points are outliers in the mirrored image\n", outliers,
              candidates.size());
  EXPECT_GT(outliers, 0.8 * candidates.size());
  // An outlier by energy twice is OOB; an outlier whose interval came out negative (a match
  // behind the near end) is not escalated (DSO).
  EXPECT_GE(oob_after_two, 0.95 * outliers);

  // An outlier followed by a good trace is not OOB.
  std::vector<Candidate> again = Candidates();
  int recovered = 0;
  int tried = 0;
  for (Candidate& c : again) {
    if (c.point.TraceOn(other, Pair(0)) != TraceStatus::kOutlier) continue;
    ++tried;
    recovered += c.point.TraceOn(target(1), Pair(1)) == TraceStatus::kGood;
  }
  EXPECT_GT(recovered, 0.7 * tried);
}

// Depth-only activation: from the midpoint of a 2-target interval, the fit against all five
// targets lands on the true inverse depth.
TEST_F(ImmaturePointTest, ActivationConvergesToTrueDepth) {
  std::vector<Candidate> candidates = Candidates();
  std::vector<ActivationTarget> targets;
  for (int i = 0; i < kNumTargets; ++i) targets.push_back({&target(i), Pair(i)});
  int activatable = 0;
  int activated = 0;
  int within = 0;
  int all_inliers = 0;
  std::vector<double> start_errors;
  std::vector<double> errors;
  std::vector<double> pixel_errors;  // the depth error as a shift in the 5 cm target
  for (Candidate& c : candidates) {
    c.point.TraceOn(target(0), Pair(0));
    c.point.TraceOn(target(1), Pair(1));
    if (!CanActivate(c.point)) continue;
    ++activatable;
    const double mid = c.Midpoint();
    const std::optional<ActivationResult> r = OptimizeImmaturePoint(c.point, targets);
    if (!r) continue;
    ++activated;
    ASSERT_EQ(r->states.size(), targets.size());
    EXPECT_GE(r->hessian, 100.0f);
    all_inliers += r->num_inliers == kNumTargets;
    const double error = c.RelativeError(r->idepth);
    start_errors.push_back(c.RelativeError(mid));
    errors.push_back(error);
    pixel_errors.push_back(camera().fx * 0.01 * kNumTargets *
                           std::abs(static_cast<double>(r->idepth - c.true_idepth)));
    within += error < 0.02;
  }
  std::vector<double> sorted = pixel_errors;
  std::sort(sorted.begin(), sorted.end());
  std::printf(
      "  %zu points, %d activatable, %d activated (%d with 5 inliers); relative error median "
      "%.4f -> %.4f, within 2 %%: %d; as a 5 cm disparity: median %.3f px, 90th %.3f px\n",
      candidates.size(), activatable, activated, all_inliers, Median(start_errors), Median(errors),
      within, Median(pixel_errors), sorted.empty() ? 0.0 : sorted[sorted.size() * 9 / 10]);
  ASSERT_GT(activatable, 500);
  EXPECT_GT(activated, 0.9 * activatable);
  // The misses are mostly far points (2–4 m) on slanted surfaces, where 2 % is 0.1–0.2 px and
  // the one-depth pattern model itself errs by that much.
  EXPECT_GE(within, 0.9 * activated);
  EXPECT_LT(Median(errors), 0.6 * Median(start_errors));
  EXPECT_GE(all_inliers, 0.9 * activated);
}

TEST_F(ImmaturePointTest, ActivationRejectsPointsWithoutGradientAlongTheLines) {
  const FramePyramid stripes = Stripes(camera());
  ImmaturePoint point(stripes, {300, 243, 1});
  point.SetInterval(0.3f, 0.6f);
  std::vector<ActivationTarget> targets;
  for (double tx : {-0.02, -0.04, 0.03}) {
    targets.push_back({&stripes, HostToTarget::Make(Motion(tx, 0, 0, 0, 0, 0), camera())});
  }
  ActivationFailure failure = ActivationFailure::kNoInliers;
  EXPECT_FALSE(OptimizeImmaturePoint(point, targets, {}, &failure).has_value());
  EXPECT_EQ(failure, ActivationFailure::kWeak);

  // With vertical motion the same point is well conditioned: the stripes of a plane at
  // inverse depth 0.5 slide along y, and the fit finds it from the midpoint 0.45.
  constexpr double kTrueIdepth = 0.5;
  std::vector<FramePyramid> shifted;
  const std::vector<double> vertical_motions = {-0.02, -0.04, 0.03};
  for (double ty : vertical_motions) {
    shifted.push_back(Stripes(camera(), camera().fy * ty * kTrueIdepth));
  }
  std::vector<ActivationTarget> vertical;
  for (std::size_t i = 0; i < shifted.size(); ++i) {
    vertical.push_back(
        {&shifted[i], HostToTarget::Make(Motion(0, vertical_motions[i], 0, 0, 0, 0), camera())});
  }
  const std::optional<ActivationResult> r = OptimizeImmaturePoint(point, vertical);
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->idepth, kTrueIdepth, 0.002);
  EXPECT_EQ(r->num_inliers, 3);
  // An unbounded point has no midpoint.
  EXPECT_FALSE(OptimizeImmaturePoint(ImmaturePoint(stripes, {300, 243, 1}), vertical));
}

TEST(ImmaturePointOptions, Validate) {
  TraceOptions trace;
  EXPECT_NO_THROW(trace.Validate());
  trace.max_steps = 100;
  EXPECT_THROW(trace.Validate(), InputError);
  ActivationOptions activation;
  EXPECT_NO_THROW(activation.Validate());
  activation.first_outlier_slack = 0.5f;
  EXPECT_THROW(activation.Validate(), InputError);
}

}  // namespace
}  // namespace mgso::odometry
