#pragma once
// Windowed photometric bundle adjustment (DSO's FullSystem::optimize with its
// EnergyFunctional): Gauss-Newton over the keyframes' poses and affine brightness and the
// points' inverse depths, every residual being the 8-pixel pattern of a point in another
// keyframe,
//   r = w · (I_t(π(T_th π⁻¹(p, ρ))) − a_ht (I_h(p) − b_h) − b_t),
// with the depths eliminated by the Schur complement, the marginalization prior, the affine
// priors, First-Estimate Jacobians for the poses, and the gauge: a prior pins the segment's
// first keyframe while it is in the window; every step is kept out of the gauge directions
// the system leaves undetermined (the scale about that keyframe while it is pinned, all 7
// (9 with free brightness) once it is gone). DSO carries the first keyframe's prior into
// the marginalization prior and projects the full gauge anyway, which makes the two fight
// and slows convergence. Also the marginalization of points and frames into the prior.
//
// Used by the window optimization thread only.

#include <vector>

#include "mgso/odometry/back_end/window.h"
#include "mgso/util/options.h"

namespace mgso::odometry {

struct WindowOptimizerOptions {
  int min_iterations = 1;                // setting_minOptIterations
  int max_iterations = 6;                // setting_maxOptIterations
  int max_iterations_small = 15;         // with 3 or fewer keyframes (DSO)
  double lambda = 1e-5;                  // fixed damping (SOLVER_FIX_LAMBDA)
  double convergence_factor = 1.2;       // setting_thOptIterations
  float depth_prior = 2500.0f;           // initializer points' depth prior (setting_idepthFixPrior)
  double marginalization_weight = 0.25;  // setting_margWeightFac
  // Priors pinning the segment's first keyframe (DSO's initial priors, in unscaled units).
  double gauge_translation_prior = 4e10;
  double gauge_rotation_prior = 1e11;
  double gauge_affine_a_prior = 1e12;
  double gauge_affine_b_prior = 1e8;

  template <class V>
  void VisitFields(V&& v) {
    v("min_iterations", min_iterations);
    v("max_iterations", max_iterations);
    v("max_iterations_small", max_iterations_small);
    v("lambda", lambda);
    v("convergence_factor", convergence_factor);
    v("depth_prior", depth_prior);
    v("marginalization_weight", marginalization_weight);
    v("gauge_translation_prior", gauge_translation_prior);
    v("gauge_rotation_prior", gauge_rotation_prior);
    v("gauge_affine_a_prior", gauge_affine_a_prior);
    v("gauge_affine_b_prior", gauge_affine_b_prior);
  }
  void Validate() const;
};

// The marginalization prior over the window's keyframes (in window order), linearized at
// their linearization points: E(δ) ≈ ½ δᵀ H δ + bᵀ δ.
struct MarginalizationPrior {
  Eigen::MatrixXd H;
  Eigen::VectorXd b;
  int num_frames() const { return static_cast<int>(b.size()) / kFrameDim; }
  // Appends zero rows/columns for a keyframe added at the end of the window.
  void AddFrame();
};

struct WindowOptimizationResult {
  int iterations = 0;
  bool converged = false;
  double rmse = 0.0;  // √(energy / (8 · residuals in)) after the last step
  int num_residuals = 0;
  bool finite = true;
};

class WindowOptimizer {
 public:
  using Options = WindowOptimizerOptions;
  WindowOptimizer(const Options& options, PhotometricMode mode);

  // Optimizes the window (oldest first; the newest keyframe last) in place. Residuals found
  // out of the image or above the energy thresholds are removed at the end, and the
  // newest keyframe's linearization point moves to its optimized state.
  WindowOptimizationResult Optimize(std::vector<Keyframe*>& window, MarginalizationPrior& prior);

  // Evaluates every residual at the current state (states, energies, projections) without
  // changing the state; returns the total energy of the residuals in.
  double EvaluateAll(std::vector<Keyframe*>& window, bool remove_bad_residuals);

  // DSO's setNewFrameEnergyTH for the newest keyframe from its residuals' energies.
  void UpdateNewestEnergyThreshold(std::vector<Keyframe*>& window);

  // Moves points (hosted by window[host_index]'s keyframes) into the prior: their
  // linearization's Schur complement, weighted by marginalization_weight.
  void MarginalizePoints(const std::vector<Keyframe*>& window,
                         const std::vector<std::pair<int, int>>& points,  // (host index, point)
                         MarginalizationPrior& prior);

  // Marginalizes window[index] out of the prior (its priors added first) and removes its
  // rows. The caller removes the keyframe, its points and residuals into it.
  void MarginalizeFrame(const std::vector<Keyframe*>& window, int index,
                        MarginalizationPrior& prior);

  // The gauge directions of the frames' states at their linearization points: 6 global pose
  // and 1 scale, plus 2 of the affine brightness when it is free; [8K, 7 or 9].
  static Eigen::MatrixXd GaugeNullspace(const std::vector<Keyframe*>& window,
                                        bool free_brightness = false);
  // The gauge directions left undetermined by the system: all of GaugeNullspace, or, while
  // a keyframe with the gauge prior is in the window, those that leave it in place.
  static Eigen::MatrixXd FreeGaugeDirections(const std::vector<Keyframe*>& window,
                                             bool free_brightness);

  // The full linear system (frames and the depths' Schur complement) at the current state,
  // priors included: exposed for tests. points_out, when given, receives every point's
  // depth rows.
  void BuildSystem(const std::vector<Keyframe*>& window, const MarginalizationPrior& prior,
                   Eigen::MatrixXd* H, Eigen::VectorXd* b, double* energy, int* num_residuals,
                   std::vector<PointSystem>* points_out = nullptr);

  const Options& options() const { return options_; }

 private:
  Options options_;
  PhotometricMode mode_;
  AffinePrior affine_prior_;
};

}  // namespace mgso::odometry
