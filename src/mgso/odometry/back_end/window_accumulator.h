#pragma once
// The accumulation of the window's Gauss-Newton system from residual linearizations, in the
// relative coordinates of each (host, target) pair (DSO's AccumulatedTopHessian with its
// adHost / adTarget maps).
//
// A residual's 17 columns (host pose, a, b; target pose, a, b; inverse depth) are a fixed
// linear map of 9 relative ones, constant per pair at the linearization points (FEJ):
//   host pose = ξ_rel · (−Adj(T_th)),  target pose = ξ_rel,
//   host a, b = a_ht·α, a_ht·β,        target a, b = −a_ht·α, −β,
// where ξ_rel is the relative-pose column (the pixel gradient times the centre's warp
// Jacobian, shared by the pattern), α = s (I_h − b_h) and β = s (s: the IRLS weight). So
// each residual only sums products of 2-vectors over its pattern (ΣggT, Σg·α, …), lifts
// them through its 2×6 warp Jacobian into the pair's 8×8 relative block, and the pairs are
// mapped to the frames' blocks once per system. Equal to Σ JᵀJ of the dense Jacobians up to
// rounding (window_accumulator_test.cc checks it).
//
// Used by the window optimization thread only; not thread-safe.

#include <vector>

#include "mgso/odometry/back_end/window_residual.h"
#include "mgso/odometry/back_end/window_system.h"

namespace mgso::odometry {

class WindowAccumulator {
 public:
  // A system over `num_frames` frames (8 states each), all sums zero.
  explicit WindowAccumulator(int num_frames);

  // Adds one residual of the pair (host, target) (frame indices): the frames' part into the
  // pair's relative block, the depth rows into `point`.
  void Add(const ResidualLinearization& lin, const PairPrecalc& pair, int host, int target,
           PointSystem* point);

  // Adds the frames' system accumulated so far to H [8n×8n] and b [8n].
  void AddTo(Eigen::MatrixXd* H, Eigen::VectorXd* b) const;

 private:
  // A pair's sums in relative coordinates (ξ_rel, α, β) and the maps M to the frames'
  // states: a frame's Jacobian columns are J_rel · M, so it receives Mᵀ H M and Mᵀ b.
  struct Pair {
    bool used = false;
    Mat8d H = Mat8d::Zero();
    Vec8d b = Vec8d::Zero();
    Mat8d to_host;
    Mat8d to_target;
  };
  static void MakeMaps(const PairPrecalc& pair, Pair* p);

  int n_;
  std::vector<Pair> pairs_;  // [host · n + target]
};

// The dense reference of the same sums: adds JᵀJ and Jᵀr of the residual's full 8×17
// Jacobian (DenseJacobian) to H, b and the point's rows (for tests and benchmarks).
void AccumulateDense(const ResidualLinearization& lin, const PairPrecalc& pair, int host,
                     int target, Eigen::MatrixXd* H, Eigen::VectorXd* b, PointSystem* point);

}  // namespace mgso::odometry
