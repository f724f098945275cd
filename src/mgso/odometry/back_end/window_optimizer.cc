#include "mgso/odometry/back_end/window_optimizer.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include "mgso/odometry/back_end/window_accumulator.h"
#include "mgso/odometry/back_end/window_residual.h"
#include "mgso/util/error.h"

namespace mgso::odometry {

void WindowOptimizerOptions::Validate() const {
  Require(min_iterations >= 0 && max_iterations >= min_iterations, "odometry.window.max_iterations",
          "must be at least min_iterations");
  Require(max_iterations_small >= 1, "odometry.window.max_iterations_small", "must be at least 1");
  Require(lambda >= 0, "odometry.window.lambda", "must be non-negative");
  Require(convergence_factor > 0, "odometry.window.convergence_factor", "must be positive");
  Require(marginalization_weight > 0 && marginalization_weight <= 1,
          "odometry.window.marginalization_weight", "must be in (0, 1]");
}

void MarginalizationPrior::AddFrame() {
  const int n = static_cast<int>(b.size());
  Eigen::MatrixXd grown = Eigen::MatrixXd::Zero(n + kFrameDim, n + kFrameDim);
  Eigen::VectorXd grown_b = Eigen::VectorXd::Zero(n + kFrameDim);
  if (n > 0) {
    grown.topLeftCorner(n, n) = H;
    grown_b.head(n) = b;
  }
  H = std::move(grown);
  b = std::move(grown_b);
}

namespace {

int IndexOfKeyframe(const std::vector<Keyframe*>& window, int id) {
  for (int i = 0; i < static_cast<int>(window.size()); ++i) {
    if (window[i]->id == id) return i;
  }
  return -1;
}

// Every (host, target) pair of the window, at [host · n + target] (the diagonal unused).
std::vector<PairPrecalc> MakeAllPairs(const std::vector<Keyframe*>& window,
                                      const PinholeCamera& camera) {
  const std::size_t n = window.size();
  std::vector<PairPrecalc> pairs(n * n);
  for (std::size_t h = 0; h < n; ++h) {
    for (std::size_t t = 0; t < n; ++t) {
      if (h != t) pairs[h * n + t] = MakePairPrecalc(*window[h], *window[t], camera);
    }
  }
  return pairs;
}

}  // namespace

WindowOptimizer::WindowOptimizer(const Options& options, PhotometricMode mode)
    : options_(options), mode_(mode), affine_prior_(AffinePriorFor(mode)) {
  options_.Validate();
}

void WindowOptimizer::BuildSystem(const std::vector<Keyframe*>& window,
                                  const MarginalizationPrior& prior, Eigen::MatrixXd* H,
                                  Eigen::VectorXd* b, double* energy, int* num_residuals,
                                  std::vector<PointSystem>* points_out) {
  const int n = static_cast<int>(window.size());
  MGSO_CHECK(prior.num_frames() == n,
             "prior over " << prior.num_frames() << " frames, window of " << n);
  const PinholeCamera& camera = window.front()->frame->pyramid.cameras[0];
  H->setZero(kFrameDim * n, kFrameDim * n);
  b->setZero(kFrameDim * n);
  double total_energy = 0.0;
  int count = 0;
  if (points_out != nullptr) points_out->clear();

  const std::vector<PairPrecalc> pairs = MakeAllPairs(window, camera);
  ResidualLinearization lin;
  WindowAccumulator accumulator(n);
  for (int h = 0; h < n; ++h) {
    Keyframe& host = *window[h];
    for (ActivePoint& point : host.points) {
      PointSystem system;
      for (PointResidual& residual : point.residuals) {
        const int t = IndexOfKeyframe(window, residual.target);
        if (t < 0) continue;
        const PairPrecalc& pair = pairs[h * n + t];
        residual.state = EvaluateResidual(point, host, *window[t], pair, camera, &residual, &lin);
        if (residual.state != ResidualState::kIn) continue;
        accumulator.Add(lin, pair, h, t, &system);
        total_energy += static_cast<double>(residual.energy);
        ++count;
      }
      point.idepth_hessian = static_cast<float>(system.H_dd);
      system.H_dd += static_cast<double>(point.depth_prior);
      if (points_out != nullptr) points_out->push_back(std::move(system));
    }
  }
  accumulator.AddTo(H, b);

  // Priors: affine (per photometric mode, towards a = b = 0), the gauge of the segment's
  // first keyframe (pinned at its linearization point), and the marginalization prior
  // evaluated at the current state (b_M + H_M δ).
  const double prior_a = affine_prior_.a / 100.0;  // DSO's priors are on a/10 and b/1000
  const double prior_b = affine_prior_.b / 1e6;
  Eigen::VectorXd delta(kFrameDim * n);
  for (int k = 0; k < n; ++k) {
    const Keyframe& kf = *window[k];
    delta.segment<kFrameDim>(kFrameDim * k) = kf.delta;
    const int o = kFrameDim * k;
    const AffineBrightness ab = kf.brightness();
    (*H)(o + 6, o + 6) += prior_a;
    (*b)[o + 6] += prior_a * ab.a;
    (*H)(o + 7, o + 7) += prior_b;
    (*b)[o + 7] += prior_b * ab.b;
    if (kf.gauge_prior) {
      Vec8d p;
      p << Vec3d::Constant(options_.gauge_translation_prior),
          Vec3d::Constant(options_.gauge_rotation_prior), options_.gauge_affine_a_prior,
          options_.gauge_affine_b_prior;
      H->block<kFrameDim, kFrameDim>(o, o) += p.asDiagonal();
      b->segment<kFrameDim>(o) += p.cwiseProduct(kf.delta);
    }
  }
  *H += prior.H;
  *b += prior.b + prior.H * delta;
  *energy = total_energy;
  *num_residuals = count;
}

Eigen::MatrixXd WindowOptimizer::GaugeNullspace(const std::vector<Keyframe*>& window,
                                                bool free_brightness) {
  const int n = static_cast<int>(window.size());
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(kFrameDim * n, free_brightness ? 9 : 7);
  for (int k = 0; k < n; ++k) {
    const SE3d& T = window[k]->cam_from_world_fej;
    // A change of world frame p_w' = Exp(ε) p_w moves every cam_from_world by
    // Exp(−Adj(T) ε) on the left; scaling the world by (1 + ε) scales the translations.
    N.block<6, 6>(kFrameDim * k, 0) = -T.Adjoint();
    N.block<3, 1>(kFrameDim * k, 6) = T.translation();
    if (free_brightness) {
      // Re-expressing the global irradiance as k·B + m leaves every image unchanged with
      // a_i' = a_i − ln k and b_i' = b_i − e^{a_i} m / k.
      N(kFrameDim * k + 6, 7) = 1.0;
      N(kFrameDim * k + 7, 8) = std::exp(window[k]->brightness_fej.a);
    }
  }
  return N;
}

Eigen::MatrixXd WindowOptimizer::FreeGaugeDirections(const std::vector<Keyframe*>& window,
                                                     bool free_brightness) {
  const Eigen::MatrixXd N = GaugeNullspace(window, free_brightness);
  for (int k = 0; k < static_cast<int>(window.size()); ++k) {
    if (!window[k]->gauge_prior) continue;
    // The pinned keyframe must not move: keep the combinations of gauge directions that
    // leave its state unchanged (the null space of its rows). For the 6 pose + scale
    // directions that is the scaling about its camera centre.
    const Eigen::MatrixXd pinned_rows = N.middleRows(kFrameDim * k, kFrameDim);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(pinned_rows, Eigen::ComputeFullV);
    const Eigen::VectorXd& sigma = svd.singularValues();
    const double tolerance = 1e-9 * std::max(1.0, sigma.size() > 0 ? sigma[0] : 0.0);
    int rank = 0;
    for (int i = 0; i < sigma.size(); ++i) rank += sigma[i] > tolerance ? 1 : 0;
    return N * svd.matrixV().rightCols(N.cols() - rank);
  }
  return N;
}

WindowOptimizationResult WindowOptimizer::Optimize(std::vector<Keyframe*>& window,
                                                   MarginalizationPrior& prior) {
  WindowOptimizationResult result;
  const int n = static_cast<int>(window.size());
  if (n < 2) return result;
  const int max_iterations = n <= 3 ? options_.max_iterations_small : options_.max_iterations;
  // The step is kept out of the gauge directions the system cannot determine, so that
  // numerical noise cannot drift the window along them (see FreeGaugeDirections).
  const Eigen::MatrixXd nullspace = FreeGaugeDirections(window, mode_ == PhotometricMode::kFree);
  std::vector<std::pair<int, int>> point_index;  // (host, point) in BuildSystem's order
  for (int h = 0; h < n; ++h) {
    for (int i = 0; i < static_cast<int>(window[h]->points.size()); ++i)
      point_index.emplace_back(h, i);
  }

  Eigen::MatrixXd H;
  Eigen::VectorXd b;
  std::vector<PointSystem> points;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    double energy = 0.0;
    int count = 0;
    BuildSystem(window, prior, &H, &b, &energy, &count, &points);
    if (iteration == 0) {
      UpdateNewestEnergyThreshold(window);
    }
    result.rmse = count > 0 ? std::sqrt(energy / (kPatternSize * count)) : 0.0;
    result.num_residuals = count;
    for (const PointSystem& point : points) SubtractPointSchurComplement(point, &H, &b);
    H.diagonal() *= 1.0 + options_.lambda;
    Eigen::VectorXd x = SolveScaled(H, b);
    if (!x.allFinite()) {
      result.finite = false;
      break;
    }
    ProjectOutNullspace(nullspace, &x);

    // Apply the step; measure its size for the convergence test (DSO's thresholds).
    double sum_a = 0, sum_b = 0, sum_t = 0, sum_r = 0;
    for (int k = 0; k < n; ++k) {
      const Vec8d step = x.segment<kFrameDim>(kFrameDim * k);
      window[k]->delta += step;
      sum_t += step.head<3>().squaredNorm();
      sum_r += step.segment<3>(3).squaredNorm();
      sum_a += step[6] * step[6];
      sum_b += step[7] * step[7];
    }
    double sum_idepth = 0;
    for (std::size_t p = 0; p < points.size(); ++p) {
      if (!(points[p].H_dd > 0)) continue;
      ActivePoint& point = window[point_index[p].first]->points[point_index[p].second];
      point.idepth += static_cast<float>(BackSubstituteDepth(points[p], x));
      sum_idepth += static_cast<double>(std::abs(point.idepth));
    }
    ++result.iterations;
    const double frames = n + 1e-4;
    const double mean_idepth = points.empty() ? 1.0 : sum_idepth / points.size();
    const double f = options_.convergence_factor;
    const bool converged = std::sqrt(sum_a / frames) < 0.005 * f &&
                           std::sqrt(sum_b / frames) < 0.05 * f &&
                           std::sqrt(sum_r / frames) < 5e-5 * f &&
                           std::sqrt(sum_t / frames) * mean_idepth < 2.5e-5 * f;
    if (converged && iteration + 1 >= options_.min_iterations) {
      result.converged = true;
      break;
    }
  }
  // The newest keyframe's linearization point was its tracked pose; from now on it is the
  // optimized one (DSO's setEvalPT after the optimization). Nothing in the prior involves
  // it yet.
  window.back()->ResetLinearizationPoint();
  EvaluateAll(window, /*remove_bad_residuals=*/true);
  return result;
}

double WindowOptimizer::EvaluateAll(std::vector<Keyframe*>& window, bool remove_bad_residuals) {
  const int n = static_cast<int>(window.size());
  if (n == 0) return 0.0;
  const PinholeCamera& camera = window.front()->frame->pyramid.cameras[0];
  const int newest = window.back()->id;
  const int second = n >= 2 ? window[n - 2]->id : -1;
  double energy = 0.0;
  for (int h = 0; h < n; ++h) {
    Keyframe& host = *window[h];
    std::vector<PairPrecalc> pairs(n);
    for (int t = 0; t < n; ++t) {
      if (t != h) pairs[t] = MakePairPrecalc(host, *window[t], camera);
    }
    for (ActivePoint& point : host.points) {
      point.last_targets = {-1, -1};
      for (PointResidual& residual : point.residuals) {
        const int t = IndexOfKeyframe(window, residual.target);
        if (t < 0) continue;
        residual.state =
            EvaluateResidual(point, host, *window[t], pairs[t], camera, &residual, nullptr);
        if (residual.state == ResidualState::kIn) energy += static_cast<double>(residual.energy);
        const int slot = residual.target == newest ? 0 : (residual.target == second ? 1 : -1);
        if (slot >= 0) {
          point.last_targets[slot] = residual.target;
          point.last_states[slot] = residual.state;
        }
      }
      if (remove_bad_residuals) {
        std::erase_if(point.residuals,
                      [](const PointResidual& r) { return r.state != ResidualState::kIn; });
      }
    }
  }
  return energy;
}

void WindowOptimizer::UpdateNewestEnergyThreshold(std::vector<Keyframe*>& window) {
  const int newest = window.back()->id;
  std::vector<float> energies;
  for (const Keyframe* host : window) {
    for (const ActivePoint& point : host->points) {
      for (const PointResidual& r : point.residuals) {
        if (r.target == newest && r.state != ResidualState::kOob) energies.push_back(r.energy);
      }
    }
  }
  if (!energies.empty()) window.back()->energy_threshold = AdaptiveEnergyThreshold(energies);
}

void WindowOptimizer::MarginalizePoints(const std::vector<Keyframe*>& window,
                                        const std::vector<std::pair<int, int>>& points,
                                        MarginalizationPrior& prior) {
  const int n = static_cast<int>(window.size());
  const PinholeCamera& camera = window.front()->frame->pyramid.cameras[0];
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(kFrameDim * n, kFrameDim * n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(kFrameDim * n);
  // Σ_p (data_p − Schur_p): the data terms summed per pair, each point's complement taken
  // from its own rows.
  const std::vector<PairPrecalc> pairs = MakeAllPairs(window, camera);
  ResidualLinearization lin;
  WindowAccumulator accumulator(n);
  for (const auto& [h, index] : points) {
    const Keyframe& host = *window[h];
    ActivePoint point = host.points[index];
    PointSystem system;
    for (PointResidual& residual : point.residuals) {
      const int t = IndexOfKeyframe(window, residual.target);
      if (t < 0) continue;
      const PairPrecalc& pair = pairs[static_cast<std::size_t>(h) * n + t];
      if (EvaluateResidual(point, host, *window[t], pair, camera, &residual, &lin) !=
          ResidualState::kIn) {
        continue;
      }
      accumulator.Add(lin, pair, h, t, &system);
    }
    system.H_dd += static_cast<double>(point.depth_prior);
    SubtractPointSchurComplement(system, &H, &b);
  }
  accumulator.AddTo(&H, &b);
  // The prior is linearized at the linearization points: at the current state δ its gradient
  // must equal b, so store b − H δ.
  Eigen::VectorXd delta(kFrameDim * n);
  for (int k = 0; k < n; ++k) delta.segment<kFrameDim>(kFrameDim * k) = window[k]->delta;
  const double w = options_.marginalization_weight;
  prior.H += w * H;
  prior.b += w * (b - H * delta);
}

void WindowOptimizer::MarginalizeFrame(const std::vector<Keyframe*>& window, int index,
                                       MarginalizationPrior& prior) {
  const Keyframe& kf = *window[index];
  const int o = kFrameDim * index;
  // The frame's own priors go into the prior before it is eliminated (at its
  // linearization point: the affine prior's gradient there is p·a_fej).
  const double prior_a = affine_prior_.a / 100.0;
  const double prior_b = affine_prior_.b / 1e6;
  prior.H(o + 6, o + 6) += prior_a;
  prior.b[o + 6] += prior_a * kf.brightness_fej.a;
  prior.H(o + 7, o + 7) += prior_b;
  prior.b[o + 7] += prior_b * kf.brightness_fej.b;
  // The gauge prior of the segment's first keyframe is not carried into the prior: once
  // that keyframe leaves, the gauge is free and the optimizer keeps its steps out of it.
  MarginalizeBlock(o, kFrameDim, &prior.H, &prior.b);
}

}  // namespace mgso::odometry
