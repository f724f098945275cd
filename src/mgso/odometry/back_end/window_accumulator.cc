#include "mgso/odometry/back_end/window_accumulator.h"

#include "mgso/util/error.h"

namespace mgso::odometry {
namespace {

// Adds h_fd to the point's coupling with `frame` (one entry per frame).
void AddCoupling(int frame, const Vec8d& h_fd, PointSystem* point) {
  for (auto& [f, h] : point->H_fd) {
    if (f == frame) {
      h += h_fd;
      return;
    }
  }
  point->H_fd.emplace_back(frame, h_fd);
}

}  // namespace

WindowAccumulator::WindowAccumulator(int num_frames)
    : n_(num_frames), pairs_(static_cast<std::size_t>(num_frames) * num_frames) {
  MGSO_CHECK(num_frames >= 0, "negative frame count " << num_frames);
}

void WindowAccumulator::MakeMaps(const PairPrecalc& pair, Pair* p) {
  // Columns (window_residual.h): host pose = ξ_rel (−Adj), host a, b = a_ht (α, β);
  // target pose = ξ_rel, target a, b = (−a_ht α, −β).
  p->to_host.setZero();
  p->to_host.topLeftCorner<6, 6>() = pair.minus_adjoint_fej;
  p->to_host(6, 6) = pair.a_rel_fej;
  p->to_host(7, 7) = pair.a_rel_fej;
  p->to_target.setZero();
  p->to_target.topLeftCorner<6, 6>().setIdentity();
  p->to_target(6, 6) = -pair.a_rel_fej;
  p->to_target(7, 7) = -1.0;
}

void WindowAccumulator::Add(const ResidualLinearization& lin, const PairPrecalc& pair, int host,
                            int target, PointSystem* point) {
  MGSO_CHECK(host >= 0 && host < n_ && target >= 0 && target < n_ && host != target,
             "bad pair (" << host << ", " << target << ") in a window of " << n_);
  Pair& p = pairs_[static_cast<std::size_t>(host) * n_ + target];
  if (!p.used) {
    MakeMaps(pair, &p);
    p.used = true;
  }
  // Sums over the pattern of products of the per-pixel 2-vectors: g (weighted gradient)
  // and a = (α, β = s).
  Eigen::Matrix<double, kPatternSize, 2> a;
  a.col(0) = lin.alpha;
  a.col(1) = lin.weight;
  const Eigen::Matrix2d s_gg = lin.gradient.transpose().lazyProduct(lin.gradient);
  const Eigen::Matrix2d s_ga = lin.gradient.transpose().lazyProduct(a);
  const Eigen::Matrix2d s_aa = a.transpose().lazyProduct(a);
  const Eigen::Vector2d s_gr = lin.gradient.transpose().lazyProduct(lin.r);
  const Eigen::Vector2d s_ar = a.transpose().lazyProduct(lin.r);

  // Lift through the warp Jacobians D (2×6) and D_ρ (2×1).
  const Eigen::Matrix<double, 2, 6>& D = lin.d_pixel_d_pose;
  const Eigen::Vector2d& D_rho = lin.d_pixel_d_idepth;
  const Eigen::Matrix<double, 2, 6> gg_D = s_gg * D;
  const Eigen::Matrix<double, 6, 2> pose_affine = D.transpose() * s_ga;
  p.H.topLeftCorner<6, 6>() += D.transpose() * gg_D;
  p.H.block<6, 2>(0, 6) += pose_affine;
  p.H.block<2, 6>(6, 0) += pose_affine.transpose();
  p.H.bottomRightCorner<2, 2>() += s_aa;
  p.b.head<6>() += D.transpose() * s_gr;
  p.b.tail<2>() += s_ar;

  // The depth rows: H_dd, b_d, and the coupling (relative, then per frame).
  const Eigen::Vector2d gg_rho = s_gg * D_rho;
  point->H_dd += D_rho.dot(gg_rho);
  point->b_d += D_rho.dot(s_gr);
  Vec8d coupling;
  coupling.head<6>() = gg_D.transpose() * D_rho;
  coupling.tail<2>() = s_ga.transpose() * D_rho;
  AddCoupling(host, p.to_host.transpose() * coupling, point);
  AddCoupling(target, p.to_target.transpose() * coupling, point);
}

void WindowAccumulator::AddTo(Eigen::MatrixXd* H, Eigen::VectorXd* b) const {
  MGSO_CHECK(
      H->rows() == kFrameDim * n_ && H->cols() == kFrameDim * n_ && b->size() == kFrameDim * n_,
      "system of " << H->rows() << " rows for " << n_ << " frames");
  for (int h = 0; h < n_; ++h) {
    for (int t = 0; t < n_; ++t) {
      const Pair& p = pairs_[static_cast<std::size_t>(h) * n_ + t];
      if (!p.used) continue;
      const Mat8d H_host = p.H * p.to_host;  // [relative, host]
      const Mat8d H_target = p.H * p.to_target;
      const Mat8d ht = p.to_host.transpose() * H_target;
      H->block<kFrameDim, kFrameDim>(kFrameDim * h, kFrameDim * h) +=
          p.to_host.transpose() * H_host;
      H->block<kFrameDim, kFrameDim>(kFrameDim * h, kFrameDim * t) += ht;
      H->block<kFrameDim, kFrameDim>(kFrameDim * t, kFrameDim * h) += ht.transpose();
      H->block<kFrameDim, kFrameDim>(kFrameDim * t, kFrameDim * t) +=
          p.to_target.transpose() * H_target;
      b->segment<kFrameDim>(kFrameDim * h) += p.to_host.transpose() * p.b;
      b->segment<kFrameDim>(kFrameDim * t) += p.to_target.transpose() * p.b;
    }
  }
}

void AccumulateDense(const ResidualLinearization& lin, const PairPrecalc& pair, int host,
                     int target, Eigen::MatrixXd* H, Eigen::VectorXd* b, PointSystem* point) {
  const Eigen::Matrix<double, kPatternSize, kResidualColumns> J = DenseJacobian(lin, pair);
  const Eigen::Matrix<double, kResidualColumns, kResidualColumns> JtJ = J.transpose() * J;
  const Eigen::Matrix<double, kResidualColumns, 1> Jtr = J.transpose() * lin.r;
  // The residual's columns: host frame, target frame, then the point's inverse depth.
  constexpr int kHost = 0;
  constexpr int kTarget = kFrameDim;
  constexpr int kDepth = 2 * kFrameDim;
  static_assert(kDepth + 1 == kResidualColumns);
  const int h = kFrameDim * host;
  const int t = kFrameDim * target;
  H->block<kFrameDim, kFrameDim>(h, h) += JtJ.block<kFrameDim, kFrameDim>(kHost, kHost);
  H->block<kFrameDim, kFrameDim>(h, t) += JtJ.block<kFrameDim, kFrameDim>(kHost, kTarget);
  H->block<kFrameDim, kFrameDim>(t, h) += JtJ.block<kFrameDim, kFrameDim>(kTarget, kHost);
  H->block<kFrameDim, kFrameDim>(t, t) += JtJ.block<kFrameDim, kFrameDim>(kTarget, kTarget);
  b->segment<kFrameDim>(h) += Jtr.segment<kFrameDim>(kHost);
  b->segment<kFrameDim>(t) += Jtr.segment<kFrameDim>(kTarget);
  point->H_dd += JtJ(kDepth, kDepth);
  point->b_d += Jtr[kDepth];
  AddCoupling(host, JtJ.block<kFrameDim, 1>(kHost, kDepth), point);
  AddCoupling(target, JtJ.block<kFrameDim, 1>(kTarget, kDepth), point);
}

}  // namespace mgso::odometry
