#include "mgso/odometry/back_end/window_system.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "mgso/util/error.h"

namespace mgso::odometry {

void SubtractPointSchurComplement(const PointSystem& point, Eigen::MatrixXd* H,
                                  Eigen::VectorXd* b) {
  if (!(point.H_dd > 0)) return;
  const double inv = 1.0 / point.H_dd;
  for (const auto& [fi, hi] : point.H_fd) {
    b->segment<kFrameDim>(kFrameDim * fi) -= hi * (point.b_d * inv);
    for (const auto& [fj, hj] : point.H_fd) {
      H->block<kFrameDim, kFrameDim>(kFrameDim * fi, kFrameDim * fj) -= hi * hj.transpose() * inv;
    }
  }
}

double BackSubstituteDepth(const PointSystem& point, const Eigen::VectorXd& x) {
  double sum = point.b_d;
  for (const auto& [f, h] : point.H_fd) sum += h.dot(x.segment<kFrameDim>(kFrameDim * f));
  return -sum / point.H_dd;
}

Eigen::VectorXd SolveScaled(const Eigen::MatrixXd& H, const Eigen::VectorXd& b) {
  const Eigen::VectorXd scale = (H.diagonal().cwiseAbs().array() + 10.0).sqrt().inverse().matrix();
  const Eigen::MatrixXd scaled = scale.asDiagonal() * H * scale.asDiagonal();
  const Eigen::VectorXd y = scaled.ldlt().solve(-(scale.asDiagonal() * b));
  return scale.asDiagonal() * y;
}

void ProjectOutNullspace(const Eigen::MatrixXd& N, Eigen::VectorXd* x) {
  if (N.cols() == 0) return;
  // The pseudo-inverse of NᵀN copes with (near-)dependent gauge directions.
  const Eigen::MatrixXd NtN = N.transpose() * N;
  const Eigen::VectorXd coefficients =
      NtN.completeOrthogonalDecomposition().solve(N.transpose() * *x);
  *x -= N * coefficients;
}

void MarginalizeBlock(int start, int size, Eigen::MatrixXd* H, Eigen::VectorXd* b) {
  const int n = static_cast<int>(H->rows());
  MGSO_CHECK(start >= 0 && size > 0 && start + size <= n, "bad block to marginalize");
  // Move the block to the end (permute rows and columns).
  std::vector<int> order;
  order.reserve(n);
  for (int i = 0; i < n; ++i) {
    if (i < start || i >= start + size) order.push_back(i);
  }
  for (int i = start; i < start + size; ++i) order.push_back(i);
  Eigen::MatrixXd P(n, n);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) {
    q[i] = (*b)[order[i]];
    for (int j = 0; j < n; ++j) P(i, j) = (*H)(order[i], order[j]);
  }
  const int keep = n - size;
  const Eigen::VectorXd s = (P.diagonal().cwiseAbs().array() + 10.0).sqrt().matrix();
  const Eigen::VectorXd s_inv = s.cwiseInverse();
  Eigen::MatrixXd Ps = s_inv.asDiagonal() * P * s_inv.asDiagonal();
  Eigen::VectorXd qs = s_inv.asDiagonal() * q;
  Eigen::MatrixXd block = Ps.bottomRightCorner(size, size);
  block = 0.5 * (block + block.transpose());
  Eigen::MatrixXd block_inv = block.inverse();
  block_inv = 0.5 * (block_inv + block_inv.transpose());
  const Eigen::MatrixXd coupling_times_inv =
      Ps.bottomLeftCorner(size, keep).transpose() * block_inv;  // [keep, size]
  Eigen::MatrixXd reduced =
      Ps.topLeftCorner(keep, keep) - coupling_times_inv * Ps.bottomLeftCorner(size, keep);
  Eigen::VectorXd reduced_b = qs.head(keep) - coupling_times_inv * qs.tail(size);
  reduced = s.head(keep).asDiagonal() * reduced * s.head(keep).asDiagonal();
  reduced_b = s.head(keep).asDiagonal() * reduced_b;
  *H = 0.5 * (reduced + reduced.transpose());
  *b = reduced_b;
}

}  // namespace mgso::odometry
