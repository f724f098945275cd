#include "mgso/splat/densification.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <numeric>

#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::splat {
namespace {

bool FiniteNonNegative(double x) { return std::isfinite(x) && x >= 0; }

float Sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

float MaxScale(const Gaussians& g, int i) {
  const float* s = g.log_scale.data() + 3 * static_cast<std::ptrdiff_t>(i);
  return std::exp(std::max({s[0], s[1], s[2]}));
}

// Every row operation starts here: moments are created if the optimizer has none yet, and
// a misaligned optimizer or statistics store is a bug caught before anything changes.
void CheckAligned(const Gaussians& params, Adam* adam, const DensificationStats* stats) {
  if (adam != nullptr) adam->EnsureMoments(params);
  if (stats != nullptr) {
    MGSO_CHECK(stats->size() == 0 || stats->size() == params.size(),
               "densification statistics of " << stats->size() << " rows for " << params.size()
                                              << " Gaussians");
  }
}

// Appends all rows of `rows` to *params, zero moments and zero statistics.
void AppendRowsAligned(const Gaussians& rows, Gaussians* params, Adam* adam,
                       DensificationStats* stats) {
  for (int k = 0; k < rows.size(); ++k) params->AppendRow(rows, k);
  if (adam != nullptr) adam->AppendZeros(rows.size());
  if (stats != nullptr && stats->size() > 0) stats->AppendZeros(rows.size());
}

// Standard normal samples by Box-Muller over SplitMix64, so that a seed gives the same
// children on every platform (std::normal_distribution is implementation-defined).
class NormalSampler {
 public:
  explicit NormalSampler(SplitMix64* rng) : rng_(rng) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1]: log stays finite
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(angle);
    has_spare_ = true;
    return r * std::cos(angle);
  }

 private:
  double Uniform() { return rng_->Uniform(); }  // [0, 1)
  SplitMix64* rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// R(q̄)·v for the raw quaternion (w, x, y, z) at q (identity for a zero quaternion).
void RotateByQuaternion(const float* q, const double v[3], double out[3]) {
  const double w0 = q[0], x0 = q[1], y0 = q[2], z0 = q[3];
  const double norm = std::sqrt(w0 * w0 + x0 * x0 + y0 * y0 + z0 * z0);
  if (!(norm > 0)) {
    std::copy_n(v, 3, out);
    return;
  }
  const double w = w0 / norm, x = x0 / norm, y = y0 / norm, z = z0 / norm;
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  for (int row = 0; row < 3; ++row) {
    out[row] = r[row][0] * v[0] + r[row][1] * v[1] + r[row][2] * v[2];
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Options and statistics.

void DensificationOptions::Validate(std::string_view at) const {
  Require(strategy == "3dgs" || strategy == "absgs", at, "strategy",
          "must be '3dgs' or 'absgs', got '" + strategy + "'");
  Require(interval > 0, at, "interval", "must be positive");
  Require(start_iteration >= 0, at, "start_iteration", "must be non-negative");
  Require(stop_iteration >= start_iteration, at, "stop_iteration",
          "must not be below start_iteration");
  Require(FiniteNonNegative(grad_threshold), at, "grad_threshold",
          "must be finite and non-negative");
  Require(FiniteNonNegative(abs_grad_threshold), at, "abs_grad_threshold",
          "must be finite and non-negative");
  Require(FiniteNonNegative(percent_dense), at, "percent_dense", "must be finite and non-negative");
  Require(min_opacity >= 0 && min_opacity < 1, at, "min_opacity", "must be in [0, 1)");
  Require(FiniteNonNegative(max_screen_radius), at, "max_screen_radius",
          "must be finite and non-negative (0 = off)");
  Require(FiniteNonNegative(max_world_size), at, "max_world_size",
          "must be finite and non-negative (0 = off)");
  Require(opacity_reset_interval >= 0, at, "opacity_reset_interval",
          "must be non-negative (0 = off)");
  Require(opacity_reset_value > 0 && opacity_reset_value < 1, at, "opacity_reset_value",
          "must be in (0, 1)");
  Require(split_count >= 1, at, "split_count", "must be at least 1");
  Require(std::isfinite(split_scale_factor) && split_scale_factor > 0, at, "split_scale_factor",
          "must be positive");
}

DensificationStrategy DensificationOptions::strategy_kind() const {
  return strategy == "absgs" ? DensificationStrategy::kAbsGs : DensificationStrategy::kOriginal;
}

void DensificationStats::Reset(int n) {
  const auto rows = static_cast<std::size_t>(n);
  grad_sum.assign(rows, 0.0f);
  abs_grad_sum.assign(rows, 0.0f);
  count.assign(rows, 0);
  max_radius.assign(rows, 0);
}

void DensificationStats::AppendZeros(int n) {
  const auto rows = static_cast<std::size_t>(size() + n);
  grad_sum.resize(rows, 0.0f);
  abs_grad_sum.resize(rows, 0.0f);
  count.resize(rows, 0);
  max_radius.resize(rows, 0);
}

void DensificationStats::Compact(std::span<const std::uint8_t> keep) {
  MGSO_CHECK(static_cast<int>(keep.size()) == size(),
             "keep mask of " << keep.size() << " rows for " << size());
  std::size_t out = 0;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (!keep[i]) continue;
    grad_sum[out] = grad_sum[i];
    abs_grad_sum[out] = abs_grad_sum[i];
    count[out] = count[i];
    max_radius[out] = max_radius[i];
    ++out;
  }
  grad_sum.resize(out);
  abs_grad_sum.resize(out);
  count.resize(out);
  max_radius.resize(out);
}

float DensificationStats::MeanGrad(int i) const {
  const auto k = static_cast<std::size_t>(i);
  return count[k] > 0 ? grad_sum[k] / static_cast<float>(count[k]) : 0.0f;
}

float DensificationStats::MeanAbsGrad(int i) const {
  const auto k = static_cast<std::size_t>(i);
  return count[k] > 0 ? abs_grad_sum[k] / static_cast<float>(count[k]) : 0.0f;
}

// ---------------------------------------------------------------------------------------
// Row operations.

void AppendGaussians(const Gaussians& rows, Gaussians* params, Adam* adam,
                     DensificationStats* stats) {
  MGSO_CHECK(params != nullptr, "no parameters");
  CheckAligned(*params, adam, stats);
  AppendRowsAligned(rows, params, adam, stats);
}

void DuplicateGaussians(std::span<const std::int32_t> rows, Gaussians* params, Adam* adam,
                        DensificationStats* stats) {
  MGSO_CHECK(params != nullptr, "no parameters");
  CheckAligned(*params, adam, stats);
  // Copied out first: appending a row of a vector to itself would read through iterators
  // that the reallocation invalidates.
  Gaussians copies;
  copies.sh_degree = params->sh_degree;
  copies.Reserve(static_cast<int>(rows.size()));
  for (const std::int32_t i : rows) copies.AppendRow(*params, i);
  AppendRowsAligned(copies, params, adam, stats);
}

void SplitGaussians(std::span<const std::int32_t> rows, int count, float scale_factor,
                    SplitMix64* rng, Gaussians* params, Adam* adam, DensificationStats* stats) {
  MGSO_CHECK(params != nullptr && rng != nullptr, "no parameters or generator");
  MGSO_CHECK(count >= 1 && scale_factor > 0,
             "bad split: " << count << " children, scale factor " << scale_factor);
  CheckAligned(*params, adam, stats);
  const float log_factor = std::log(scale_factor);
  NormalSampler normal(rng);
  Gaussians children;
  children.sh_degree = params->sh_degree;
  children.Reserve(static_cast<int>(rows.size()) * count);
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(params->size()), 1);
  for (const std::int32_t parent : rows) {
    MGSO_CHECK(parent >= 0 && parent < params->size(), "row " << parent << " out of range");
    keep[static_cast<std::size_t>(parent)] = 0;
    const float* mean = params->position.data() + 3 * static_cast<std::ptrdiff_t>(parent);
    const float* log_scale = params->log_scale.data() + 3 * static_cast<std::ptrdiff_t>(parent);
    const float* rotation = params->rotation.data() + 4 * static_cast<std::ptrdiff_t>(parent);
    for (int c = 0; c < count; ++c) {
      // A sample of the parent's own distribution 𝒩(μ, R diag(s)² Rᵀ).
      double local[3];
      for (int k = 0; k < 3; ++k) local[k] = std::exp(double{log_scale[k]}) * normal.Next();
      double offset[3];
      RotateByQuaternion(rotation, local, offset);
      const int child = children.size();
      children.AppendRow(*params, parent);
      for (int k = 0; k < 3; ++k) {
        const auto index = static_cast<std::size_t>(3 * child + k);
        children.position[index] = static_cast<float>(double{mean[k]} + offset[k]);
        children.log_scale[index] = log_scale[k] - log_factor;
      }
    }
  }
  RemoveGaussians(keep, params, adam, stats);
  AppendRowsAligned(children, params, adam, stats);
}

void RemoveGaussians(std::span<const std::uint8_t> keep, Gaussians* params, Adam* adam,
                     DensificationStats* stats) {
  MGSO_CHECK(params != nullptr, "no parameters");
  CheckAligned(*params, adam, stats);
  params->Compact(keep);
  if (adam != nullptr) adam->Compact(keep);
  if (stats != nullptr && stats->size() > 0) stats->Compact(keep);
}

void ResetOpacity(float max_opacity, Gaussians* params, Adam* adam) {
  MGSO_CHECK(params != nullptr, "no parameters");
  MGSO_CHECK(max_opacity > 0 && max_opacity < 1, "bad reset opacity " << max_opacity);
  CheckAligned(*params, adam, nullptr);
  const float max_logit = std::log(max_opacity / (1.0f - max_opacity));
  for (float& logit : params->opacity_logit) logit = std::min(logit, max_logit);
  if (adam != nullptr) adam->ZeroMoments(Param::kOpacity);
}

int PruneByOpacity(float min_opacity, Gaussians* params, Adam* adam, DensificationStats* stats) {
  MGSO_CHECK(params != nullptr, "no parameters");
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(params->size()));
  int removed = 0;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    keep[i] = Sigmoid(params->opacity_logit[i]) >= min_opacity ? 1 : 0;
    removed += 1 - keep[i];
  }
  if (removed > 0) RemoveGaussians(keep, params, adam, stats);
  return removed;
}

// ---------------------------------------------------------------------------------------
// The strategy.

Densifier::Densifier(const DensificationOptions& options)
    : options_(options), strategy_(options.strategy_kind()), rng_(options.seed) {
  options_.Validate();
}

void Densifier::AccumulateStats(const ProjectedGradients& grads,
                                const std::vector<std::int32_t>& radius, int width, int height,
                                ThreadPool* pool) {
  const int n = static_cast<int>(radius.size() / 2);
  MGSO_CHECK(
      radius.size() == 2 * static_cast<std::size_t>(n) && grads.mean2d.size() == radius.size(),
      "view statistics of " << grads.mean2d.size() / 2 << " gradient rows and " << radius.size() / 2
                            << " radius rows");
  const bool has_abs = grads.abs_mean2d.size() == radius.size();
  MGSO_CHECK(has_abs || strategy_ != DensificationStrategy::kAbsGs,
             "AbsGS densification needs the rasterizer's abs_mean2d gradients");
  MGSO_CHECK(stats_.size() <= n,
             "densification statistics of " << stats_.size() << " rows for a view of " << n);
  stats_.AppendZeros(n - stats_.size());
  // 3DGS's means2D are in NDC, so its thresholds are in units of ∂L/∂(u·2/W).
  const float half_width = 0.5f * static_cast<float>(width);
  const float half_height = 0.5f * static_cast<float>(height);
  const auto accumulate = [&](int begin, int end) {
    for (auto i = static_cast<std::size_t>(begin); i < static_cast<std::size_t>(end); ++i) {
      const std::int32_t r = std::max(radius[2 * i], radius[2 * i + 1]);
      if (r <= 0) continue;  // culled in this view
      const float gu = grads.mean2d[2 * i] * half_width;
      const float gv = grads.mean2d[2 * i + 1] * half_height;
      stats_.grad_sum[i] += std::sqrt(gu * gu + gv * gv);
      if (has_abs) {
        const float au = grads.abs_mean2d[2 * i] * half_width;
        const float av = grads.abs_mean2d[2 * i + 1] * half_height;
        stats_.abs_grad_sum[i] += std::sqrt(au * au + av * av);
      }
      stats_.count[i] += 1;
      stats_.max_radius[i] = std::max(stats_.max_radius[i], r);
    }
  };
  if (pool != nullptr && pool->num_threads() > 1) {
    // (One captured reference: std::function stores it without allocating.)
    pool->ParallelFor(0, n, 8192, [&accumulate](int begin, int end) { accumulate(begin, end); });
  } else {
    accumulate(0, n);
  }
}

DensifyResult Densifier::Step(int iteration, Gaussians* params, Adam* adam, float scene_extent) {
  MGSO_CHECK(params != nullptr, "no parameters");
  DensifyResult result;
  if (iteration >= options_.stop_iteration) return result;
  if (iteration > options_.start_iteration && iteration % options_.interval == 0) {
    result = DensifyAndPrune(iteration, params, adam, scene_extent);
  }
  if (options_.opacity_reset_interval > 0 && iteration % options_.opacity_reset_interval == 0) {
    ResetOpacity(static_cast<float>(options_.opacity_reset_value), params, adam);
    result.opacity_reset = true;
  }
  return result;
}

namespace {

// Keeps the entries with keep[i] != 0, in order.
void KeepMarked(std::span<const std::uint8_t> keep, std::vector<std::int32_t>* values) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < values->size(); ++i) {
    if (keep[i] != 0) (*values)[out++] = (*values)[i];
  }
  values->resize(out);
}

}  // namespace

DensifyResult Densifier::DensifyAndPrune(int iteration, Gaussians* params, Adam* adam,
                                         float extent) {
  DensifyResult result;
  result.densified = true;
  // Rows appended since the last view (new Gaussians) have not been seen: zero statistics.
  MGSO_CHECK(stats_.size() <= params->size(), "densification statistics of "
                                                  << stats_.size() << " rows for " << params->size()
                                                  << " Gaussians");
  stats_.AppendZeros(params->size() - stats_.size());

  // Clone small Gaussians and split large ones where the view-space gradient is large.
  // The two sets are disjoint (by size), and both are chosen before either changes rows.
  const float dense_size = static_cast<float>(options_.percent_dense) * extent;
  const bool abs_split = strategy_ == DensificationStrategy::kAbsGs;
  const auto grad_threshold = static_cast<float>(options_.grad_threshold);
  const auto split_threshold =
      static_cast<float>(abs_split ? options_.abs_grad_threshold : options_.grad_threshold);
  std::vector<std::int32_t> clone_rows;
  std::vector<std::int32_t> split_rows;
  for (int i = 0; i < params->size(); ++i) {
    if (MaxScale(*params, i) <= dense_size) {
      if (stats_.MeanGrad(i) >= grad_threshold) clone_rows.push_back(i);
    } else {
      const float grad = abs_split ? stats_.MeanAbsGrad(i) : stats_.MeanGrad(i);
      if (grad >= split_threshold) split_rows.push_back(i);
    }
  }
  // The rows' origins through the same operations: clones appended, split parents removed
  // and their children appended parent by parent, then the pruned rows removed.
  std::vector<std::int32_t>& origin = result.origin;
  origin.resize(static_cast<std::size_t>(params->size()));
  std::iota(origin.begin(), origin.end(), 0);
  origin.insert(origin.end(), clone_rows.begin(), clone_rows.end());
  std::vector<std::uint8_t> not_split(origin.size(), 1);
  for (const std::int32_t parent : split_rows) not_split[static_cast<std::size_t>(parent)] = 0;
  KeepMarked(not_split, &origin);
  for (const std::int32_t parent : split_rows)
    origin.insert(origin.end(), options_.split_count, parent);

  DuplicateGaussians(clone_rows, params, adam, &stats_);
  SplitGaussians(split_rows, options_.split_count, static_cast<float>(options_.split_scale_factor),
                 &rng_, params, adam, &stats_);
  result.cloned = static_cast<int>(clone_rows.size());
  result.split = static_cast<int>(split_rows.size());

  // Prune transparent Gaussians and, past the first opacity reset, oversized ones. New rows
  // have no screen radius yet (zero statistics), so only their opacity and world size count.
  const bool size_limits = iteration > options_.opacity_reset_interval;
  const auto min_opacity = static_cast<float>(options_.min_opacity);
  const auto max_radius = static_cast<float>(options_.max_screen_radius);
  const float max_size = static_cast<float>(options_.max_world_size) * extent;
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(params->size()), 1);
  for (int i = 0; i < params->size(); ++i) {
    bool prune = Sigmoid(params->opacity_logit[static_cast<std::size_t>(i)]) < min_opacity;
    if (size_limits) {
      prune = prune ||
              (max_radius > 0 &&
               static_cast<float>(stats_.max_radius[static_cast<std::size_t>(i)]) > max_radius);
      prune = prune || (max_size > 0 && MaxScale(*params, i) > max_size);
    }
    keep[static_cast<std::size_t>(i)] = prune ? 0 : 1;
    result.pruned += prune ? 1 : 0;
  }
  if (result.pruned > 0) {
    RemoveGaussians(keep, params, adam, &stats_);
    KeepMarked(keep, &origin);
  }
  MGSO_CHECK(static_cast<int>(origin.size()) == params->size(), "row origins out of step");
  stats_.Reset(0);  // the next interval gathers afresh
  return result;
}

}  // namespace mgso::splat
