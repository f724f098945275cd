#include "mgso/odometry/back_end/window_optimizer.h"

#include <random>

#include <gtest/gtest.h>

#include "mgso/odometry/back_end/window_residual.h"
#include "mgso/odometry/front_end/pixel_selector.h"
#include "mgso/testing/numeric_diff.h"
#include "mgso/testing/odometry_test_util.h"

namespace mgso::odometry {
namespace {

using testing::SyntheticScene;
using testing::SyntheticView;

// A window of keyframes of the room at their true poses, each hosting selected points at
// their true inverse depth with residuals in every other keyframe.
class WindowFixture : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { room_ = new SyntheticScene("room"); }
  static void TearDownTestSuite() { delete room_; }

  void MakeWindow(const std::vector<int>& trajectory_frames, int points_per_keyframe) {
    keyframes_.clear();
    views_.clear();
    for (std::size_t k = 0; k < trajectory_frames.size(); ++k) {
      views_.push_back(room_->View(room_->TrajectoryPose(trajectory_frames[k]), 1.0f, 0.0f,
                                   trajectory_frames[k]));
      auto kf = std::make_unique<Keyframe>();
      kf->id = static_cast<int>(k);
      kf->frame_id = trajectory_frames[k];
      kf->frame = views_.back().frame;
      kf->cam_from_world_fej = views_.back().world_from_cam.Inverse();
      kf->gauge_prior = k == 0;
      kf->energy_threshold = 1e6f;  // no outliers from thresholds in these tests
      keyframes_.push_back(std::move(kf));
    }
    for (std::size_t k = 0; k < keyframes_.size(); ++k) {
      PixelSelector selector;
      const SyntheticView& view = views_[k];
      for (const SelectedPixel& s : selector.Select(view.frame->pyramid, points_per_keyframe)) {
        const float z = view.depth(s.x, s.y);
        if (!(z > 0.1f) || testing::OnDepthEdge(view.depth, s.x, s.y)) continue;
        ActivePoint point;
        if (!MakeActivePoint(view.frame->pyramid, static_cast<float>(s.x), static_cast<float>(s.y),
                             1.0f / z, s.type, &point)) {
          continue;
        }
        for (std::size_t t = 0; t < keyframes_.size(); ++t) {
          if (t != k) point.residuals.push_back({keyframes_[t]->id});
        }
        keyframes_[k]->points.push_back(point);
      }
    }
    window_.clear();
    for (auto& kf : keyframes_) window_.push_back(kf.get());
    prior_ = MarginalizationPrior();
    for (std::size_t k = 0; k < keyframes_.size(); ++k) prior_.AddFrame();
  }

  // The frames' system after eliminating the depths, data terms only.
  Eigen::MatrixXd ReducedDataHessian() {
    WindowOptimizerOptions options;
    options.gauge_translation_prior = options.gauge_rotation_prior = 0;
    options.gauge_affine_a_prior = options.gauge_affine_b_prior = 0;
    WindowOptimizer optimizer(options, PhotometricMode::kFree);
    Eigen::MatrixXd H;
    Eigen::VectorXd b;
    double energy;
    int count;
    std::vector<PointSystem> points;
    optimizer.BuildSystem(window_, prior_, &H, &b, &energy, &count, &points);
    for (const PointSystem& p : points) SubtractPointSchurComplement(p, &H, &b);
    return H;
  }

  static SyntheticScene* room_;
  std::vector<SyntheticView> views_;
  std::vector<std::unique_ptr<Keyframe>> keyframes_;
  std::vector<Keyframe*> window_;
  MarginalizationPrior prior_;
};
SyntheticScene* WindowFixture::room_ = nullptr;

// The gauge directions of the pose part (6 rigid + 1 scale) as relative null-space residual.
double NullspaceResidual(const Eigen::MatrixXd& H, const Eigen::MatrixXd& N) {
  // Only the pose rows/columns carry the gauge (a, b are not part of it).
  return (H * N).norm() / (H.norm() * N.norm());
}

TEST_F(WindowFixture, ReducedSystemHasTheSevenGaugeDirectionsAsNullspace) {
  MakeWindow({150, 156, 162, 168}, 300);
  const Eigen::MatrixXd H = ReducedDataHessian();
  const Eigen::MatrixXd N = WindowOptimizer::GaugeNullspace(window_);
  EXPECT_LT(NullspaceResidual(H, N), 1e-9);
  // ... and no other direction is that flat: a random pose direction is not.
  Eigen::MatrixXd random = Eigen::MatrixXd::Random(H.rows(), 1);
  EXPECT_GT(NullspaceResidual(H, random), 1e-4);
}

TEST_F(WindowFixture, FirstEstimateJacobiansKeepThePriorsNullspace) {
  MakeWindow({150, 156, 162, 168}, 300);
  // Move the states away from the linearization points, as optimization does.
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  for (Keyframe* kf : window_) {
    for (int i = 0; i < 6; ++i) kf->delta[i] = (i < 3 ? 0.01 : 0.005) * n(rng);
  }
  WindowOptimizerOptions options;
  options.gauge_translation_prior = options.gauge_rotation_prior = 0;
  options.gauge_affine_a_prior = options.gauge_affine_b_prior = 0;
  WindowOptimizer optimizer(options, PhotometricMode::kFree);
  // Marginalize keyframe 0's points, then keyframe 0.
  std::vector<std::pair<int, int>> points;
  for (int i = 0; i < static_cast<int>(window_[0]->points.size()); ++i) points.emplace_back(0, i);
  optimizer.MarginalizePoints(window_, points, prior_);
  const Eigen::MatrixXd N_before = WindowOptimizer::GaugeNullspace(window_);
  EXPECT_LT(NullspaceResidual(prior_.H, N_before), 1e-9);
  optimizer.MarginalizeFrame(window_, 0, prior_);
  window_.erase(window_.begin());
  const Eigen::MatrixXd N_after = WindowOptimizer::GaugeNullspace(window_);
  // With FEJ the prior over the remaining frames is still flat along the gauge.
  EXPECT_LT(NullspaceResidual(prior_.H, N_after), 1e-8);

  // Without FEJ (linearizing the remaining frames at their moved states for new terms)
  // the gauge becomes observable: the null space breaks by orders of magnitude.
  MarginalizationPrior inconsistent = prior_;
  for (Keyframe* kf : window_) kf->ResetLinearizationPoint();  // Jacobians now at x ≠ x_fej
  std::vector<std::pair<int, int>> more;
  for (int i = 0; i < static_cast<int>(window_[0]->points.size()); ++i) more.emplace_back(0, i);
  optimizer.MarginalizePoints(window_, more, inconsistent);
  EXPECT_GT(NullspaceResidual(inconsistent.H, N_after), 100 * NullspaceResidual(prior_.H, N_after));
}

// On smooth images, where the interpolated central-difference gradient equals the slope of
// the bilinear surface to ~1 %, so that finite differences see the same derivative.
TEST(WindowResidual, JacobianMatchesFiniteDifferences) {
  const int w = 320;
  const int h = 240;
  const PinholeCamera camera{w, h, 260.0, 255.0, 159.5, 119.5};
  auto make_keyframe = [&](int id, double phase, const SE3d& cam_from_world,
                           AffineBrightness brightness, double exposure) {
    auto frame = std::make_shared<PreparedFrame>();
    frame->pyramid = BuildFramePyramid(testing::SmoothTestImage(w, h, phase), camera);
    frame->exposure = exposure;
    Keyframe kf;
    kf.id = id;
    kf.frame = frame;
    kf.cam_from_world_fej = cam_from_world;
    kf.brightness_fej = brightness;
    kf.energy_threshold = 1e9f;
    return kf;
  };
  const Keyframe host = make_keyframe(0, 0.0, SE3d(), {0.1, 4.0}, 2.0);
  const Keyframe target =
      make_keyframe(1, 0.3, SE3d(SO3d::Exp(Vec3d(0.01, -0.02, 0.015)), Vec3d(0.05, -0.03, 0.08)),
                    {-0.05, -3.0}, 3.0);
  int checked = 0;
  for (int i = 0; i < 30; ++i) {
    ActivePoint point;
    ASSERT_TRUE(MakeActivePoint(host.frame->pyramid, 40.0f + 8.0f * i, 30.0f + 6.0f * i,
                                0.3f + 0.03f * i, 1, &point));
    PointResidual residual{1};
    ResidualLinearization lin;
    const PairPrecalc pair = MakePairPrecalc(host, target, camera);
    if (EvaluateResidual(point, host, target, pair, camera, &residual, &lin) !=
        ResidualState::kIn) {
      continue;
    }
    auto evaluate = [&](const Eigen::VectorXd& x) {
      Keyframe h_kf = host;
      Keyframe t_kf = target;
      h_kf.delta = x.segment<8>(0);
      t_kf.delta = x.segment<8>(8);
      h_kf.ResetLinearizationPoint();  // evaluate exactly at the perturbed state
      t_kf.ResetLinearizationPoint();
      ActivePoint p = point;
      p.idepth += static_cast<float>(x[16]);
      PointResidual r{1};
      ResidualLinearization l;
      if (EvaluateResidual(p, h_kf, t_kf, MakePairPrecalc(h_kf, t_kf, camera), camera, &r, &l) !=
          ResidualState::kIn) {
        ADD_FAILURE() << "perturbed residual left the image or became an outlier";
      }
      // The raw residual times the base weights (Gauss-Newton holds the weights constant).
      return Eigen::VectorXd(l.r.cwiseQuotient(l.weight).cwiseProduct(lin.weight));
    };
    // Residuals are floats: the linear affine columns get a large step.
    Eigen::MatrixXd numeric =
        mgso::testing::NumericJacobian(evaluate, Eigen::VectorXd::Zero(17), 1e-4);
    for (int c : {6, 7, 14, 15}) {
      Eigen::VectorXd step = Eigen::VectorXd::Zero(17);
      step[c] = 1e-2;
      numeric.col(c) = (evaluate(step) - evaluate(-step)) / 2e-2;
    }
    const Eigen::MatrixXd analytic = DenseJacobian(lin, pair);
    for (int c : {6, 7, 14, 15}) {
      EXPECT_LT((numeric.col(c) - analytic.col(c)).norm(), 2e-3 * (1 + analytic.col(c).norm()))
          << "column " << c;
    }
    // The geometric columns share the centre's warp Jacobian across the pattern (DSO).
    EXPECT_LT((numeric - analytic).norm(), 0.03 * analytic.norm()) << "numeric\n"
                                                                   << numeric << "\nanalytic\n"
                                                                   << analytic;
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

// Keyframes perturbed as the tracker leaves them (a few mm, ~0.1°, i.e. about a pixel) and
// depths as the epipolar search leaves them (5 %): the window optimization brings both back
// to the truth (up to the scale gauge, which it leaves where the initial state put it).
TEST_F(WindowFixture, OptimizationRecoversPosesAndDepths) {
  MakeWindow({150, 155, 160, 165, 170}, 500);
  double truth_rmse = 0;
  {
    WindowOptimizer optimizer(WindowOptimizerOptions{}, PhotometricMode::kFree);
    Eigen::MatrixXd H;
    Eigen::VectorXd b;
    double energy;
    int count;
    optimizer.BuildSystem(window_, prior_, &H, &b, &energy, &count);
    truth_rmse = std::sqrt(energy / (kPatternSize * count));
  }
  std::vector<SE3d> truth;
  for (Keyframe* kf : window_) truth.push_back(kf->cam_from_world_fej);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  for (std::size_t k = 1; k < window_.size(); ++k) {
    Vec6d xi;
    xi << 0.002 * n(rng), 0.002 * n(rng), 0.002 * n(rng), 0.002 * n(rng), 0.002 * n(rng),
        0.002 * n(rng);
    window_[k]->cam_from_world_fej = SE3d::Exp(xi) * window_[k]->cam_from_world_fej;
  }
  std::vector<float> true_idepth;
  double initial_depth_error = 0;
  for (Keyframe* kf : window_) {
    for (ActivePoint& p : kf->points) {
      true_idepth.push_back(p.idepth);
      const double e = 0.05 * n(rng);
      p.idepth *= static_cast<float>(1.0 + e);
      initial_depth_error += std::abs(e);
    }
  }
  initial_depth_error /= static_cast<double>(true_idepth.size());

  WindowOptimizerOptions options;
  options.max_iterations = 10;
  WindowOptimizer optimizer(options, PhotometricMode::kFree);
  const WindowOptimizationResult result = optimizer.Optimize(window_, prior_);
  EXPECT_TRUE(result.finite);
  // The residual left at the truth is the renderer's interpolation noise.
  EXPECT_LT(result.rmse, 1.2 * truth_rmse);

  // Compare camera centres relative to the pinned first keyframe, after the best scale.
  const Vec3d c0 = truth[0].Inverse().translation();
  double num = 0, den = 0;
  for (std::size_t k = 1; k < window_.size(); ++k) {
    const Vec3d est = window_[k]->world_from_cam().translation() - c0;
    const Vec3d tru = truth[k].Inverse().translation() - c0;
    num += est.dot(tru);
    den += tru.squaredNorm();
  }
  const double scale = num / den;
  EXPECT_NEAR(scale, 1.0, 0.05);
  for (std::size_t k = 1; k < window_.size(); ++k) {
    const Vec3d est = window_[k]->world_from_cam().translation() - c0;
    const Vec3d tru = truth[k].Inverse().translation() - c0;
    EXPECT_LT((est - scale * tru).norm(), 5e-4) << "keyframe " << k;
    const SE3d error = window_[k]->cam_from_world() * truth[k].Inverse();
    EXPECT_LT(error.rotation().Log().norm() * 180 / M_PI, 0.02) << "keyframe " << k;
  }
  std::size_t i = 0;
  std::vector<double> errors;
  for (Keyframe* kf : window_)
    for (ActivePoint& p : kf->points)
      errors.push_back(
          std::abs(static_cast<double>(p.idepth) * scale / double{true_idepth[i++]} - 1));
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.2 * initial_depth_error);
}

}  // namespace
}  // namespace mgso::odometry
