#include "mgso/splat/adam.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::splat {
namespace {

bool NonNegativeRate(double lr) { return std::isfinite(lr) && lr >= 0; }

// The scalars of one step, each rounded to float once from double (1 − β in float would
// be off by 1e-5 relative for β₂ = 0.999).
struct StepCoefficients {
  float beta1, one_minus_beta1, beta2, one_minus_beta2;
  float step_size;       // lr / (1 − β₁ᵗ)
  float inv_bias2_sqrt;  // 1 / √(1 − β₂ᵗ)
  float eps;
};

// One Adam update of a flat array: m ← β₁m + (1−β₁)g, v ← β₂v + (1−β₂)g²,
// p ← p − lr/(1−β₁ᵗ) · m / (√v/√(1−β₂ᵗ) + ε), the bias-corrected form PyTorch uses. One
// pass over memory (the update is memory bound). The square root is the exact IEEE one:
// this file is compiled with -fno-math-errno so that the loop vectorizes (sqrtps) —
// Eigen's array sqrt under EIGEN_FAST_MATH is an approximation used only on the aligned
// part of an array, which made results depend on heap addresses.
void AdamUpdate(const StepCoefficients& c, std::size_t n, float* param, const float* grad, float* m,
                float* v) {
  for (std::size_t i = 0; i < n; ++i) {
    const float g = grad[i];
    m[i] = c.beta1 * m[i] + c.one_minus_beta1 * g;
    v[i] = c.beta2 * v[i] + c.one_minus_beta2 * g * g;
    param[i] -= c.step_size * m[i] / (std::sqrt(v[i]) * c.inv_bias2_sqrt + c.eps);
  }
}

bool SameShape(const Gaussians& a, const Gaussians& b) {
  if (a.sh_degree != b.sh_degree) return false;
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    if (a.Data(param).size() != b.Data(param).size()) return false;
  }
  return true;
}

}  // namespace

void AdamOptions::Validate(std::string_view at) const {
  Require(std::isfinite(position_lr_init) && position_lr_init > 0, at, "position_lr_init",
          "must be positive (the schedule is log-linear)");
  Require(std::isfinite(position_lr_final) && position_lr_final > 0, at, "position_lr_final",
          "must be positive (the schedule is log-linear)");
  Require(position_lr_steps > 0, at, "position_lr_steps", "must be positive");
  Require(NonNegativeRate(color_lr), at, "color_lr", "must be finite and non-negative");
  Require(NonNegativeRate(sh_rest_lr), at, "sh_rest_lr", "must be finite and non-negative");
  Require(NonNegativeRate(opacity_lr), at, "opacity_lr", "must be finite and non-negative");
  Require(NonNegativeRate(log_scale_lr), at, "log_scale_lr", "must be finite and non-negative");
  Require(NonNegativeRate(rotation_lr), at, "rotation_lr", "must be finite and non-negative");
  Require(beta1 >= 0 && beta1 < 1, at, "beta1", "must be in [0, 1)");
  Require(beta2 >= 0 && beta2 < 1, at, "beta2", "must be in [0, 1)");
  Require(std::isfinite(eps) && eps > 0, at, "eps", "must be positive");
}

Adam::Adam(const AdamOptions& options, float scene_extent)
    : options_(options), scene_extent_(scene_extent) {
  options_.Validate();
  MGSO_CHECK(std::isfinite(scene_extent) && scene_extent > 0,
             "scene extent must be positive, got " << scene_extent);
}

float Adam::PositionLearningRate(int step) const {
  const double t = std::clamp(static_cast<double>(step) / options_.position_lr_steps, 0.0, 1.0);
  const double log_lr =
      (1.0 - t) * std::log(options_.position_lr_init) + t * std::log(options_.position_lr_final);
  return static_cast<float>(std::exp(log_lr) * double{scene_extent_});
}

float Adam::LearningRate(Param p) const {
  switch (p) {
    case Param::kPosition:
      return PositionLearningRate(step_);
    case Param::kLogScale:
      return static_cast<float>(options_.log_scale_lr);
    case Param::kRotation:
      return static_cast<float>(options_.rotation_lr);
    case Param::kOpacity:
      return static_cast<float>(options_.opacity_lr);
    case Param::kColor:
      return static_cast<float>(options_.color_lr);
    case Param::kShRest:
      return static_cast<float>(options_.sh_rest_lr);
  }
  return 0.0f;
}

void Adam::Step(Gaussians* params, const Gaussians& grads, ThreadPool* pool) {
  MGSO_CHECK(params != nullptr, "no parameters");
  MGSO_CHECK(SameShape(*params, grads),
             "gradients of " << grads.size() << " rows (degree " << grads.sh_degree << ") for "
                             << params->size() << " (degree " << params->sh_degree << ")");
  EnsureMoments(*params);
  // Rates belong to the step being taken (the schedule's step 0 is the first update);
  // the bias corrections to the step count after it (t ≥ 1).
  float lr[kNumParams];
  for (int p = 0; p < kNumParams; ++p) lr[p] = LearningRate(static_cast<Param>(p));
  ++step_;
  const double beta1 = options_.beta1;
  const double beta2 = options_.beta2;
  const double bias1 = 1.0 - std::pow(beta1, step_);
  const double bias2 = 1.0 - std::pow(beta2, step_);
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    const StepCoefficients c = {static_cast<float>(beta1),
                                static_cast<float>(1.0 - beta1),
                                static_cast<float>(beta2),
                                static_cast<float>(1.0 - beta2),
                                static_cast<float>(double{lr[p]} / bias1),
                                static_cast<float>(1.0 / std::sqrt(bias2)),
                                static_cast<float>(options_.eps)};
    float* values = params->Data(param).data();
    const float* grad = grads.Data(param).data();
    float* m = first_moment_.Data(param).data();
    float* v = second_moment_.Data(param).data();
    const int n = static_cast<int>(params->Data(param).size());
    if (pool == nullptr || pool->num_threads() == 1) {
      AdamUpdate(c, static_cast<std::size_t>(n), values, grad, m, v);
      continue;
    }
    const StepCoefficients* coefficients = &c;
    pool->ParallelFor(0, n, 16384, [&](int begin, int end) {
      AdamUpdate(*coefficients, static_cast<std::size_t>(end - begin), values + begin, grad + begin,
                 m + begin, v + begin);
    });
  }
}

void Adam::EnsureMoments(const Gaussians& params) {
  if (first_moment_.empty() && second_moment_.empty()) {
    first_moment_ = Gaussians::ZerosLike(params);
    second_moment_ = Gaussians::ZerosLike(params);
    return;
  }
  MGSO_CHECK(SameShape(first_moment_, params) && SameShape(second_moment_, params),
             "Adam moments of " << first_moment_.size() << " rows (degree "
                                << first_moment_.sh_degree << ") for parameters of "
                                << params.size() << " rows (degree " << params.sh_degree
                                << "): rows changed without the optimizer");
}

void Adam::AppendZeros(int n) {
  first_moment_.AppendZeros(n);
  second_moment_.AppendZeros(n);
}

void Adam::Compact(std::span<const std::uint8_t> keep) {
  first_moment_.Compact(keep);
  second_moment_.Compact(keep);
}

void Adam::ZeroMoments(Param p) {
  for (Gaussians* moment : {&first_moment_, &second_moment_}) {
    std::vector<float>& data = moment->Data(p);
    std::fill(data.begin(), data.end(), 0.0f);
  }
}

}  // namespace mgso::splat
