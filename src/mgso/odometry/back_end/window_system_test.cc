#include "mgso/odometry/back_end/window_system.h"

#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace mgso::odometry {
namespace {

// A random sparse bundle-adjustment-shaped problem: K frames (8 dims each), P points, each
// point seen from 2–3 frames; built from random Jacobians so that it is positive definite.
struct Problem {
  int frames = 0;
  std::vector<PointSystem> points;
  Eigen::MatrixXd H_ff;
  Eigen::VectorXd b_f;
  Eigen::MatrixXd dense_H;  // [8K + P]
  Eigen::VectorXd dense_b;
};

Problem MakeProblem(int frames, int num_points, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  Problem p;
  p.frames = frames;
  const int nf = kFrameDim * frames;
  const int dim = nf + num_points;
  p.dense_H = Eigen::MatrixXd::Zero(dim, dim);
  p.dense_b = Eigen::VectorXd::Zero(dim);
  for (int i = 0; i < num_points; ++i) {
    // Each point: a few residual rows touching its frames and its depth.
    std::vector<int> seen = {i % frames, (i + 1) % frames};
    if (i % 3 == 0) seen.push_back((i + 2) % frames);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, dim);
    for (int r = 0; r < 6; ++r) {
      for (int f : seen)
        for (int c = 0; c < kFrameDim; ++c) J(r, kFrameDim * f + c) = n(rng);
      J(r, nf + i) = n(rng);
    }
    Eigen::VectorXd res(6);
    for (int r = 0; r < 6; ++r) res[r] = n(rng);
    p.dense_H += J.transpose() * J;
    p.dense_b += J.transpose() * res;
  }
  p.dense_H.diagonal().head(nf).array() += 0.5;  // a prior so that frames are determined
  p.H_ff = p.dense_H.topLeftCorner(nf, nf);
  p.b_f = p.dense_b.head(nf);
  for (int i = 0; i < num_points; ++i) {
    PointSystem point;
    point.H_dd = p.dense_H(nf + i, nf + i);
    point.b_d = p.dense_b[nf + i];
    for (int f = 0; f < frames; ++f) {
      const Vec8d h = p.dense_H.block<kFrameDim, 1>(kFrameDim * f, nf + i);
      if (h.norm() > 0) point.H_fd.emplace_back(f, h);
    }
    p.points.push_back(point);
  }
  return p;
}

TEST(WindowSystem, SchurComplementMatchesDenseSolve) {
  const Problem p = MakeProblem(4, 30, 1);
  Eigen::MatrixXd H = p.H_ff;
  Eigen::VectorXd b = p.b_f;
  for (const PointSystem& point : p.points) SubtractPointSchurComplement(point, &H, &b);
  const Eigen::VectorXd x = SolveScaled(H, b);
  const Eigen::VectorXd dense = p.dense_H.ldlt().solve(-p.dense_b);
  const int nf = kFrameDim * p.frames;
  EXPECT_LT((x - dense.head(nf)).norm(), 1e-9 * (1 + dense.norm()));
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    EXPECT_NEAR(BackSubstituteDepth(p.points[i], x), dense[nf + i], 1e-9 * (1 + dense.norm()));
  }
}

TEST(WindowSystem, SchurSumsDuplicateFrameEntries) {
  PointSystem point;
  point.H_dd = 2.0;
  point.b_d = 1.0;
  Vec8d h = Vec8d::LinSpaced(1, 8);
  point.H_fd = {{0, h}, {0, h}};  // the same frame twice = 2h
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(8, 8);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(8);
  SubtractPointSchurComplement(point, &H, &b);
  const Eigen::MatrixXd expected =
      Eigen::MatrixXd::Identity(8, 8) - (2 * h) * (2 * h).transpose() / 2.0;
  EXPECT_LT((H - expected).norm(), 1e-12);
  EXPECT_LT((b + 2 * h * 0.5).norm(), 1e-12);
}

TEST(WindowSystem, MarginalizationMatchesDenseSchurAndKeepsTheSolution) {
  const Problem p = MakeProblem(4, 30, 2);
  // Reduce the points first (the frames' system), then marginalize frame 1.
  Eigen::MatrixXd H = p.H_ff;
  Eigen::VectorXd b = p.b_f;
  for (const PointSystem& point : p.points) SubtractPointSchurComplement(point, &H, &b);
  const Eigen::MatrixXd H_full = H;
  const Eigen::VectorXd b_full = b;
  MarginalizeBlock(8, 8, &H, &b);
  ASSERT_EQ(H.rows(), 24);
  // Dense Schur complement of the same block.
  std::vector<int> keep;
  for (int i = 0; i < 32; ++i)
    if (i < 8 || i >= 16) keep.push_back(i);
  Eigen::MatrixXd Haa(24, 24), Hab(24, 8);
  Eigen::VectorXd ba(24);
  for (int i = 0; i < 24; ++i) {
    ba[i] = b_full[keep[i]];
    for (int j = 0; j < 24; ++j) Haa(i, j) = H_full(keep[i], keep[j]);
    for (int j = 0; j < 8; ++j) Hab(i, j) = H_full(keep[i], 8 + j);
  }
  const Eigen::MatrixXd Hbb = H_full.block<8, 8>(8, 8);
  const Eigen::VectorXd bb = b_full.segment<8>(8);
  const Eigen::MatrixXd expected_H = Haa - Hab * Hbb.inverse() * Hab.transpose();
  const Eigen::VectorXd expected_b = ba - Hab * Hbb.inverse() * bb;
  EXPECT_LT((H - expected_H).norm(), 1e-9 * expected_H.norm());
  EXPECT_LT((b - expected_b).norm(), 1e-9 * (1 + expected_b.norm()));
  // The kept frames' optimum is unchanged by marginalizing the others.
  const Eigen::VectorXd full = H_full.ldlt().solve(-b_full);
  const Eigen::VectorXd reduced = H.ldlt().solve(-b);
  for (int i = 0; i < 24; ++i) EXPECT_NEAR(reduced[i], full[keep[i]], 1e-9 * (1 + full.norm()));
}

TEST(WindowSystem, MarginalizingPointsThenFramesEqualsOneDenseElimination) {
  // Marginalizing points into a prior and then a frame gives the same prior as eliminating
  // both from the dense matrix at once.
  const Problem p = MakeProblem(3, 12, 3);
  Eigen::MatrixXd H = p.H_ff;
  Eigen::VectorXd b = p.b_f;
  for (const PointSystem& point : p.points) SubtractPointSchurComplement(point, &H, &b);
  MarginalizeBlock(0, 8, &H, &b);
  // Dense: eliminate frame 0 and all points.
  const int nf = 24;
  const int n = static_cast<int>(p.dense_H.rows());
  std::vector<int> keep = {};
  std::vector<int> drop = {};
  for (int i = 0; i < n; ++i) (i >= 8 && i < nf ? keep : drop).push_back(i);
  auto sub = [&](const std::vector<int>& r, const std::vector<int>& c) {
    Eigen::MatrixXd m(r.size(), c.size());
    for (std::size_t i = 0; i < r.size(); ++i)
      for (std::size_t j = 0; j < c.size(); ++j) m(i, j) = p.dense_H(r[i], c[j]);
    return m;
  };
  Eigen::VectorXd bk(keep.size()), bd(drop.size());
  for (std::size_t i = 0; i < keep.size(); ++i) bk[i] = p.dense_b[keep[i]];
  for (std::size_t i = 0; i < drop.size(); ++i) bd[i] = p.dense_b[drop[i]];
  const Eigen::MatrixXd Hdd_inv = sub(drop, drop).inverse();
  const Eigen::MatrixXd expected = sub(keep, keep) - sub(keep, drop) * Hdd_inv * sub(drop, keep);
  const Eigen::VectorXd expected_b = bk - sub(keep, drop) * Hdd_inv * bd;
  EXPECT_LT((H - expected).norm(), 1e-8 * expected.norm());
  EXPECT_LT((b - expected_b).norm(), 1e-8 * (1 + expected_b.norm()));
}

TEST(WindowSystem, ScaledSolveHandlesBadScaling) {
  // Diagonal entries from 1e-2 to 1e12 (priors next to data terms).
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(4, 4);
  H.diagonal() << 1e-2, 1.0, 1e6, 1e12;
  H(0, 1) = H(1, 0) = 0.05;
  const Eigen::VectorXd b = Eigen::Vector4d(1, 2, 3, 4);
  const Eigen::VectorXd x = SolveScaled(H, b);
  EXPECT_LT((H * x + b).norm(), 1e-9 * b.norm());
}

TEST(WindowSystem, NullspaceProjection) {
  Eigen::MatrixXd N(4, 2);
  N << 1, 0, 1, 0, 0, 1, 0, 1;
  Eigen::VectorXd x = Eigen::Vector4d(3, 1, 2, 5);
  ProjectOutNullspace(N, &x);
  EXPECT_LT((N.transpose() * x).norm(), 1e-12);
  EXPECT_NEAR(x[0], 1.0, 1e-12);
  EXPECT_NEAR(x[1], -1.0, 1e-12);
}

}  // namespace
}  // namespace mgso::odometry
