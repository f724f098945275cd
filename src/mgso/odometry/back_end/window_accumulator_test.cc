#include "mgso/odometry/back_end/window_accumulator.h"

#include <random>

#include <gtest/gtest.h>

namespace mgso::odometry {
namespace {

// A residual linearization with random (but plausible) entries: weights in (0, 1],
// gradients of tens of intensity units per pixel, warp Jacobians like those of a 500 px
// focal length at a few metres.
ResidualLinearization RandomLinearization(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0.05, 1.0);
  ResidualLinearization lin;
  for (int j = 0; j < kPatternSize; ++j) {
    lin.weight[j] = u(rng);
    lin.r[j] = lin.weight[j] * 5.0 * n(rng);
    lin.gradient(j, 0) = lin.weight[j] * 30.0 * n(rng);
    lin.gradient(j, 1) = lin.weight[j] * 30.0 * n(rng);
    lin.alpha[j] = lin.weight[j] * (100.0 + 50.0 * n(rng));
  }
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 6; ++c) lin.d_pixel_d_pose(r, c) = 200.0 * n(rng);
    lin.d_pixel_d_idepth[r] = 50.0 * n(rng);
  }
  return lin;
}

PairPrecalc RandomPair(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  const SE3d T(SO3d::Exp(Vec3d(0.1 * n(rng), 0.1 * n(rng), 0.1 * n(rng))),
               Vec3d(0.3 * n(rng), 0.3 * n(rng), 0.3 * n(rng)));
  PairPrecalc pair;
  pair.minus_adjoint_fej = -T.Adjoint();
  pair.a_rel_fej = std::exp(0.2 * n(rng));
  return pair;
}

// The per-pair accumulation in relative coordinates gives the frames' system and every
// point's rows of Σ JᵀJ, Σ Jᵀr over the dense 8×17 Jacobians.
TEST(WindowAccumulator, MatchesTheDenseSums) {
  std::mt19937 rng(11);
  constexpr int kFrames = 4;
  std::vector<PairPrecalc> pairs(kFrames * kFrames);
  for (PairPrecalc& pair : pairs) pair = RandomPair(rng);

  WindowAccumulator accumulator(kFrames);
  Eigen::MatrixXd H_dense = Eigen::MatrixXd::Zero(kFrameDim * kFrames, kFrameDim * kFrames);
  Eigen::VectorXd b_dense = Eigen::VectorXd::Zero(kFrameDim * kFrames);
  for (int p = 0; p < 40; ++p) {
    const int host = p % kFrames;
    PointSystem fast, dense;
    for (int k = 1; k <= 1 + p % 3; ++k) {  // 1–3 targets, a target twice for some points
      const int target = (host + (k == 3 ? 1 : k)) % kFrames;
      const ResidualLinearization lin = RandomLinearization(rng);
      const PairPrecalc& pair = pairs[host * kFrames + target];
      accumulator.Add(lin, pair, host, target, &fast);
      AccumulateDense(lin, pair, host, target, &H_dense, &b_dense, &dense);
    }
    EXPECT_NEAR(fast.H_dd, dense.H_dd, 1e-10 * dense.H_dd);
    EXPECT_NEAR(fast.b_d, dense.b_d, 1e-10 * (1.0 + std::abs(dense.H_dd)));
    ASSERT_EQ(fast.H_fd.size(), dense.H_fd.size());
    for (std::size_t i = 0; i < dense.H_fd.size(); ++i) {
      EXPECT_EQ(fast.H_fd[i].first, dense.H_fd[i].first);
      EXPECT_LT((fast.H_fd[i].second - dense.H_fd[i].second).norm(),
                1e-10 * dense.H_fd[i].second.norm());
    }
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(kFrameDim * kFrames, kFrameDim * kFrames);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(kFrameDim * kFrames);
  accumulator.AddTo(&H, &b);
  // Block by block, so that a wrong map of one state (e.g. the target's b) shows.
  for (int i = 0; i < kFrames; ++i) {
    for (int j = 0; j < kFrames; ++j) {
      const auto block = [&](const Eigen::MatrixXd& m) {
        return m.block<kFrameDim, kFrameDim>(kFrameDim * i, kFrameDim * j);
      };
      EXPECT_LT((block(H) - block(H_dense)).norm(), 1e-10 * H_dense.norm())
          << "block (" << i << ", " << j << ")\n"
          << block(H) << "\ndense\n"
          << block(H_dense);
    }
  }
  EXPECT_LT((b - b_dense).norm(), 1e-10 * b_dense.norm());
  EXPECT_GT(H_dense.norm(), 0.0);
}

// Nothing added: nothing changes; a system of the wrong size is refused.
TEST(WindowAccumulator, EmptyAndWrongSize) {
  const WindowAccumulator accumulator(3);
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(24, 24);
  Eigen::VectorXd b = Eigen::VectorXd::Ones(24);
  accumulator.AddTo(&H, &b);
  EXPECT_EQ(H, Eigen::MatrixXd::Identity(24, 24));
  EXPECT_EQ(b, Eigen::VectorXd::Ones(24));
  Eigen::MatrixXd small = Eigen::MatrixXd::Zero(16, 16);
  Eigen::VectorXd small_b = Eigen::VectorXd::Zero(16);
  EXPECT_ANY_THROW(accumulator.AddTo(&small, &small_b));
}

}  // namespace
}  // namespace mgso::odometry
