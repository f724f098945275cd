#pragma once
// The linear algebra of the windowed photometric bundle adjustment (DSO's EnergyFunctional):
// a system over the keyframes' 8-dimensional states (pose increment, a, b) plus one inverse
// depth per point, solved by eliminating the depths with the Schur complement
//   H_ff − Σ_p H_fp H_pp⁻¹ H_pf,   b_f − Σ_p H_fp H_pp⁻¹ b_p,
// and the marginalization of frames from the prior (H_M, b_M) by the same complement over
// an 8×8 block. Plain functions over Eigen matrices, so that tests can compare them with a
// dense solve of the same problem.

#include <utility>
#include <vector>

#include <Eigen/Core>

namespace mgso::odometry {

inline constexpr int kFrameDim = 8;  // translation (3), rotation (3), a, b
using Vec8d = Eigen::Matrix<double, kFrameDim, 1>;
using Mat8d = Eigen::Matrix<double, kFrameDim, kFrameDim>;

// One point's rows of the system: its 1×1 depth block, its gradient and its coupling to
// the frames it is seen from (host and targets; frame index into the system).
struct PointSystem {
  double H_dd = 0.0;
  double b_d = 0.0;
  std::vector<std::pair<int, Vec8d>> H_fd;  // (frame index, H_f,depth)
};

// Adds the point's Schur complement to the frames' system: H −= H_fd H_fdᵀ / H_dd,
// b −= H_fd b_d / H_dd (entries for the same frame index are summed first).
void SubtractPointSchurComplement(const PointSystem& point, Eigen::MatrixXd* H, Eigen::VectorXd* b);

// The depth increment that goes with frame increments x: −(b_d + Σ H_fdᵀ x_f) / H_dd.
double BackSubstituteDepth(const PointSystem& point, const Eigen::VectorXd& x);

// Solves H x = −b with Jacobi scaling (DSO: scale by 1/√(|diag| + 10)) and an LDLT. The
// scaling keeps the badly scaled blocks (rotation in radians against b in intensity units,
// priors of 1e10 next to data terms of 1e2) from ruining the factorization.
Eigen::VectorXd SolveScaled(const Eigen::MatrixXd& H, const Eigen::VectorXd& b);

// Removes from x its component in the span of the columns of N (the gauge directions):
// x ← x − N (NᵀN)⁺ Nᵀ x.
void ProjectOutNullspace(const Eigen::MatrixXd& N, Eigen::VectorXd* x);

// Marginalizes the block [start, start + size) out of (H, b) by the Schur complement and
// removes its rows and columns (DSO's marginalizeFrame, with the same Jacobi scaling).
void MarginalizeBlock(int start, int size, Eigen::MatrixXd* H, Eigen::VectorXd* b);

}  // namespace mgso::odometry
