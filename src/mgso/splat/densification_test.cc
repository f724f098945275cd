#include "mgso/splat/densification.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "mgso/util/error.h"
#include "mgso/util/thread_pool.h"

namespace mgso::splat {
namespace {

constexpr int kWidth = 100;  // half-size 50: an NDC gradient g is a pixel gradient g / 50
constexpr int kHeight = 100;
constexpr float kExtent = 1.0f;
constexpr float kSmall = 0.005f;  // ≤ percent_dense · extent: cloned
constexpr float kLarge = 0.05f;   // > percent_dense · extent, < 0.1 · extent: split

// Every value of every row distinct; row i's colour[0] is its id, 1000 + i.
Gaussians Distinct(int n, int degree) {
  Gaussians g = Gaussians::Zeros(n, degree);
  for (int p = 0; p < kNumParams; ++p) {
    std::vector<float>& data = g.Data(static_cast<Param>(p));
    for (std::size_t k = 0; k < data.size(); ++k)
      data[k] = 0.25f + 0.01f * static_cast<float>(k + 100 * p);
  }
  for (int i = 0; i < n; ++i)
    g.color[3 * static_cast<std::size_t>(i)] = 1000.0f + static_cast<float>(i);
  for (float& o : g.opacity_logit) o = 0.0f;  // o = 0.5
  return g;
}

void SetScale(Gaussians* g, int i, float s0, float s1, float s2) {
  const auto row = 3 * static_cast<std::size_t>(i);
  g->log_scale[row] = std::log(s0);
  g->log_scale[row + 1] = std::log(s1);
  g->log_scale[row + 2] = std::log(s2);
}

void SetScale(Gaussians* g, int i, float s) { SetScale(g, i, s, 0.5f * s, 0.25f * s); }

float Id(const Gaussians& g, int i) { return g.color[3 * static_cast<std::size_t>(i)]; }

// An optimizer whose moments are distinct for every value: m = 1 + k, v = 2 + k per param.
Adam DistinctAdam(const Gaussians& params) {
  Adam adam(AdamOptions(), kExtent);
  adam.EnsureMoments(params);
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    std::vector<float>& m = adam.first_moment().Data(param);
    std::vector<float>& v = adam.second_moment().Data(param);
    for (std::size_t k = 0; k < m.size(); ++k) {
      m[k] = 1.0f + static_cast<float>(k + 1000 * p);
      v[k] = 2.0f + static_cast<float>(k + 1000 * p);
    }
  }
  return adam;
}

// Row `i` of a equals row `j` of b in every array, bit for bit.
void ExpectRowEqual(const Gaussians& a, int i, const Gaussians& b, int j, const char* what) {
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    const auto d = static_cast<std::size_t>(a.Dims(param));
    for (std::size_t k = 0; k < d; ++k) {
      EXPECT_EQ(a.Data(param)[i * d + k], b.Data(param)[j * d + k])
          << what << ": row " << i << " vs " << j << ", param " << p << " value " << k;
    }
  }
}

void ExpectRowZero(const Gaussians& a, int i, const char* what) {
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    const auto d = static_cast<std::size_t>(a.Dims(param));
    for (std::size_t k = 0; k < d; ++k) {
      EXPECT_EQ(a.Data(param)[i * d + k], 0.0f) << what << ": row " << i << " param " << p;
    }
  }
}

// Row i of the current state (params and both moments) is row j of the original.
void ExpectSurvivor(const Gaussians& params, const Adam& adam, int i, const Gaussians& params0,
                    const Adam& adam0, int j) {
  ExpectRowEqual(params, i, params0, j, "params");
  ExpectRowEqual(adam.first_moment(), i, adam0.first_moment(), j, "first moment");
  ExpectRowEqual(adam.second_moment(), i, adam0.second_moment(), j, "second moment");
}

void ExpectZeroMoments(const Adam& adam, int i) {
  ExpectRowZero(adam.first_moment(), i, "first moment");
  ExpectRowZero(adam.second_moment(), i, "second moment");
}

// One view in which every row is visible with radius (r, r), with the given NDC gradient
// norm (all of it on u) and AbsGS statistic (all on v).
struct View {
  ProjectedGradients grads;
  std::vector<std::int32_t> radius;
};

View MakeView(const std::vector<float>& ndc_grad, const std::vector<float>& ndc_abs_grad,
              std::int32_t r = 4) {
  View view;
  const int n = static_cast<int>(ndc_grad.size());
  view.grads.Resize(n);
  view.radius.assign(2 * static_cast<std::size_t>(n), r);
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    view.grads.mean2d[2 * i] = ndc_grad[i] / (0.5f * kWidth);
    view.grads.abs_mean2d[2 * i + 1] = ndc_abs_grad[i] / (0.5f * kHeight);
  }
  return view;
}

DensificationOptions EveryIteration() {
  DensificationOptions o;
  o.start_iteration = 0;
  o.interval = 1;
  o.stop_iteration = 1 << 30;
  o.opacity_reset_interval = 0;
  return o;
}

TEST(DensificationOptions, DefaultsAndValidation) {
  DensificationOptions o;
  EXPECT_EQ(o.strategy_kind(), DensificationStrategy::kOriginal);
  EXPECT_EQ(o.interval, 100);
  EXPECT_EQ(o.start_iteration, 500);
  EXPECT_EQ(o.stop_iteration, 15000);
  EXPECT_DOUBLE_EQ(o.grad_threshold, 0.0002);
  EXPECT_DOUBLE_EQ(o.abs_grad_threshold, 0.0004);
  EXPECT_EQ(o.opacity_reset_interval, 3000);
  EXPECT_NO_THROW(o.Validate());
  o.strategy = "absgs";
  EXPECT_EQ(o.strategy_kind(), DensificationStrategy::kAbsGs);
  o.strategy = "fancy";
  try {
    o.Validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("splat.densification.strategy"), std::string::npos);
  }
  o = DensificationOptions();
  o.split_count = 0;
  EXPECT_THROW(o.Validate(), InputError);
  o = DensificationOptions();
  o.interval = 0;
  EXPECT_THROW((Densifier(o)), InputError);
}

TEST(Densifier, StatisticsUse3dgsNdcScalingAndVisibility) {
  Densifier densifier(EveryIteration());
  ProjectedGradients grads;
  grads.Resize(2);
  grads.mean2d = {1e-5f, 2e-5f, 3.0f, 4.0f};
  grads.abs_mean2d = {3e-5f, 4e-5f, 1.0f, 1.0f};
  const std::vector<std::int32_t> radius = {3, 7, 0, 0};  // row 1 culled
  densifier.AccumulateStats(grads, radius, 200, 100);
  densifier.AccumulateStats(grads, {2, 1, 0, 0}, 200, 100);
  const DensificationStats& s = densifier.stats();
  ASSERT_EQ(s.size(), 2);
  // ‖(1e-5·100, 2e-5·50)‖ = √2·1e-3 per view.
  EXPECT_NEAR(s.grad_sum[0], 2 * std::sqrt(2.0f) * 1e-3f, 1e-8f);
  EXPECT_NEAR(s.MeanGrad(0), std::sqrt(2.0f) * 1e-3f, 1e-8f);
  EXPECT_NEAR(s.MeanAbsGrad(0), std::hypot(3e-3f, 2e-3f), 1e-8f);
  EXPECT_EQ(s.count[0], 2);
  EXPECT_EQ(s.max_radius[0], 7);
  EXPECT_EQ(s.count[1], 0);
  EXPECT_EQ(s.grad_sum[1], 0.0f);
  EXPECT_EQ(s.MeanGrad(1), 0.0f);
  // Gaussians appended since: their rows start at zero.
  grads.Resize(3);
  densifier.AccumulateStats(grads, {0, 0, 0, 0, 1, 1}, 200, 100);
  EXPECT_EQ(densifier.stats().size(), 3);
  EXPECT_EQ(densifier.stats().count[2], 1);
  EXPECT_EQ(densifier.stats().count[0], 2);
}

TEST(Densifier, StatisticsOnAPoolAreTheSerialOnes) {
  // More rows than one piece of the pool's loop, some culled, appended rows included.
  const int n = 50000;
  ProjectedGradients grads;
  grads.Resize(n);
  std::vector<std::int32_t> radius(2 * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    grads.mean2d[2 * i] = 1e-4f * static_cast<float>(i % 97);
    grads.mean2d[2 * i + 1] = -3e-5f * static_cast<float>(i % 31);
    grads.abs_mean2d[2 * i] = 2e-4f * static_cast<float>(i % 13);
    grads.abs_mean2d[2 * i + 1] = 1e-4f * static_cast<float>(i % 7);
    radius[2 * i] = i % 5 == 0 ? 0 : i % 9;
    radius[2 * i + 1] = i % 5 == 0 ? 0 : i % 4;
  }
  DensificationOptions options = EveryIteration();
  options.strategy = "absgs";
  Densifier serial(options), parallel(options);
  ThreadPool pool(2);
  for (int view = 0; view < 2; ++view) {
    serial.AccumulateStats(grads, radius, 640, 480);
    parallel.AccumulateStats(grads, radius, 640, 480, &pool);
  }
  EXPECT_EQ(serial.stats().grad_sum, parallel.stats().grad_sum);
  EXPECT_EQ(serial.stats().abs_grad_sum, parallel.stats().abs_grad_sum);
  EXPECT_EQ(serial.stats().count, parallel.stats().count);
  EXPECT_EQ(serial.stats().max_radius, parallel.stats().max_radius);
  EXPECT_EQ(parallel.stats().count[5], 0);  // culled
  EXPECT_EQ(parallel.stats().count[6], 2);
  EXPECT_GT(parallel.stats().abs_grad_sum[n - 1], 0.0f);
}

TEST(Densifier, ClonesSmallGaussiansWithLargeGradients) {
  Gaussians params = Distinct(3, 1);
  SetScale(&params, 0, kSmall);  // clone
  SetScale(&params, 1, kSmall);  // small gradient
  SetScale(&params, 2, kLarge);  // small gradient
  Adam adam = DistinctAdam(params);
  const Gaussians params0 = params;
  const Adam adam0 = adam;
  Densifier densifier(EveryIteration());
  const View view = MakeView({0.001f, 0.0001f, 0.0001f}, {0, 0, 0});
  densifier.AccumulateStats(view.grads, view.radius, kWidth, kHeight);
  const DensifyResult result = densifier.Step(1, &params, &adam, kExtent);
  EXPECT_TRUE(result.densified);
  EXPECT_EQ(result.cloned, 1);
  EXPECT_EQ(result.split, 0);
  EXPECT_EQ(result.pruned, 0);
  ASSERT_EQ(params.size(), 4);
  for (int i = 0; i < 3; ++i) ExpectSurvivor(params, adam, i, params0, adam0, i);
  ExpectRowEqual(params, 3, params0, 0, "clone");  // an identical copy
  ExpectZeroMoments(adam, 3);
  EXPECT_EQ(densifier.stats().size(), 0);  // reset after the step
}

TEST(Densifier, SplitsLargeGaussiansIntoShrunkChildren) {
  Gaussians params = Distinct(3, 2);
  SetScale(&params, 0, kSmall);  // small gradient
  SetScale(&params, 1, kLarge);  // split
  SetScale(&params, 2, kLarge);  // small gradient
  Adam adam = DistinctAdam(params);
  const Gaussians params0 = params;
  const Adam adam0 = adam;
  Densifier densifier(EveryIteration());
  const View view = MakeView({0.0001f, 0.0003f, 0.0001f}, {0, 0, 0});
  densifier.AccumulateStats(view.grads, view.radius, kWidth, kHeight);
  const DensifyResult result = densifier.Step(1, &params, &adam, kExtent);
  EXPECT_EQ(result.cloned, 0);
  EXPECT_EQ(result.split, 1);
  EXPECT_EQ(result.pruned, 0);
  ASSERT_EQ(params.size(), 4);
  ExpectSurvivor(params, adam, 0, params0, adam0, 0);
  ExpectSurvivor(params, adam, 1, params0, adam0, 2);
  for (int child = 2; child < 4; ++child) {
    ExpectZeroMoments(adam, child);
    for (const Param p : {Param::kRotation, Param::kOpacity, Param::kColor, Param::kShRest}) {
      const auto d = static_cast<std::size_t>(params.Dims(p));
      for (std::size_t k = 0; k < d; ++k) {
        EXPECT_EQ(params.Data(p)[child * d + k], params0.Data(p)[d + k]);
      }
    }
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(params.log_scale[3 * child + k], params0.log_scale[3 + k] - std::log(1.6f),
                  1e-6f);
      const float offset = params.position[3 * child + k] - params0.position[3 + k];
      EXPECT_LT(std::abs(offset), 6 * kLarge);
    }
  }
  EXPECT_NE(params.position[6], params.position[9]);  // the children differ
}

TEST(Densifier, ClonesSplitsAndPrunesInOnePass) {
  Gaussians params = Distinct(4, 0);
  SetScale(&params, 0, kSmall);  // clone
  SetScale(&params, 1, kLarge);  // split
  SetScale(&params, 2, kSmall);
  params.opacity_logit[2] = -8.0f;  // o ≈ 3e-4: pruned
  SetScale(&params, 3, kLarge);     // untouched
  Adam adam = DistinctAdam(params);
  const Gaussians params0 = params;
  const Adam adam0 = adam;
  Densifier densifier(EveryIteration());
  const View view = MakeView({0.001f, 0.001f, 0.0f, 0.0f}, {0, 0, 0, 0});
  densifier.AccumulateStats(view.grads, view.radius, kWidth, kHeight);
  const DensifyResult result = densifier.Step(7, &params, &adam, kExtent);
  EXPECT_EQ(result.cloned, 1);
  EXPECT_EQ(result.split, 1);
  EXPECT_EQ(result.pruned, 1);
  // Survivors in order, then the clone, then the children.
  ASSERT_EQ(params.size(), 5);
  ExpectSurvivor(params, adam, 0, params0, adam0, 0);
  ExpectSurvivor(params, adam, 1, params0, adam0, 3);
  ExpectRowEqual(params, 2, params0, 0, "clone");
  ExpectZeroMoments(adam, 2);
  EXPECT_EQ(Id(params, 3), Id(params0, 1));
  EXPECT_EQ(Id(params, 4), Id(params0, 1));
  ExpectZeroMoments(adam, 3);
  ExpectZeroMoments(adam, 4);
  // Where each row came from: survivors 0 and 3, the clone of 0, two children of 1.
  EXPECT_EQ(result.origin, (std::vector<std::int32_t>{0, 3, 0, 1, 1}));
}

TEST(Densifier, PrunesOversizedGaussiansOnlyAfterTheFirstReset) {
  DensificationOptions options = EveryIteration();
  options.opacity_reset_interval = 3000;
  Gaussians params = Distinct(3, 0);
  SetScale(&params, 0, 0.2f * kExtent);  // > 0.1 · extent
  SetScale(&params, 1, kLarge);          // seen with a 30 px radius
  SetScale(&params, 2, kLarge);
  Adam adam = DistinctAdam(params);
  const Gaussians params0 = params;
  const Adam adam0 = adam;
  Densifier densifier(options);
  View view = MakeView({0, 0, 0}, {0, 0, 0});
  view.radius = {5, 5, 30, 2, 5, 5};
  densifier.AccumulateStats(view.grads, view.radius, kWidth, kHeight);
  EXPECT_EQ(densifier.Step(2999, &params, &adam, kExtent).pruned, 0);
  ASSERT_EQ(params.size(), 3);
  densifier.AccumulateStats(view.grads, view.radius, kWidth, kHeight);
  const DensifyResult result = densifier.Step(3001, &params, &adam, kExtent);
  EXPECT_EQ(result.pruned, 2);
  ASSERT_EQ(params.size(), 1);
  ExpectSurvivor(params, adam, 0, params0, adam0, 2);
  // Both limits can be switched off.
  options.max_screen_radius = 0;
  options.max_world_size = 0;
  Densifier lenient(options);
  Gaussians params2 = params0;
  Adam adam2 = DistinctAdam(params2);
  lenient.AccumulateStats(view.grads, view.radius, kWidth, kHeight);
  EXPECT_EQ(lenient.Step(3001, &params2, &adam2, kExtent).pruned, 0);
}

TEST(Densifier, AbsGsSplitsOnTheHomodirectionalGradient) {
  // Row 0: ordinary gradient above 0.0002, abs below 0.0004. Row 1: ordinary gradient small
  // (cancelling per-pixel gradients), abs large. Row 2: small, ordinary gradient large.
  auto run = [](const std::string& strategy, DensifyResult* result) {
    Gaussians params = Distinct(3, 0);
    SetScale(&params, 0, kLarge);
    SetScale(&params, 1, kLarge);
    SetScale(&params, 2, kSmall);
    Adam adam = DistinctAdam(params);
    DensificationOptions options = EveryIteration();
    options.strategy = strategy;
    Densifier densifier(options);
    const View view = MakeView({0.0003f, 0.00005f, 0.001f}, {0.0003f, 0.001f, 0.001f});
    densifier.AccumulateStats(view.grads, view.radius, kWidth, kHeight);
    *result = densifier.Step(1, &params, &adam, kExtent);
    std::vector<float> ids;
    for (int i = 0; i < params.size(); ++i) ids.push_back(Id(params, i));
    return ids;
  };
  DensifyResult original;
  DensifyResult absgs;
  // 3DGS: row 0 split; row 2 cloned.
  EXPECT_EQ(run("3dgs", &original), (std::vector<float>{1001, 1002, 1002, 1000, 1000}));
  EXPECT_EQ(original.split, 1);
  EXPECT_EQ(original.cloned, 1);
  // AbsGS: row 1 split; the clone still follows the ordinary gradient.
  EXPECT_EQ(run("absgs", &absgs), (std::vector<float>{1000, 1002, 1002, 1001, 1001}));
  EXPECT_EQ(absgs.split, 1);
  EXPECT_EQ(absgs.cloned, 1);
}

TEST(Densifier, AbsGsNeedsTheAbsGradients) {
  DensificationOptions options = EveryIteration();
  options.strategy = "absgs";
  Densifier densifier(options);
  ProjectedGradients grads;
  grads.Resize(2);
  grads.abs_mean2d.clear();
  EXPECT_THROW(densifier.AccumulateStats(grads, {1, 1, 1, 1}, kWidth, kHeight), InternalError);
}

TEST(DensificationOps, SplitChildrenAreSamplesOfTheParent) {
  Gaussians params = Distinct(1, 0);
  const float s[3] = {0.3f, 0.1f, 0.05f};
  SetScale(&params, 0, s[0], s[1], s[2]);
  const float q_raw[4] = {2.0f, 0.4f, -0.6f, 1.0f};  // unnormalized on purpose
  std::copy_n(q_raw, 4, params.rotation.begin());
  params.position = {1.0f, -2.0f, 3.0f};
  Adam adam = DistinctAdam(params);
  SplitMix64 rng(42);
  const int n = 20000;
  const std::vector<std::int32_t> rows = {0};
  SplitGaussians(rows, n, 1.6f, &rng, &params, &adam, nullptr);
  ASSERT_EQ(params.size(), n);
  ASSERT_EQ(adam.first_moment().size(), n);

  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    mean += Eigen::Vector3f(params.position.data() + 3 * i).cast<double>();
  }
  mean /= n;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3f(params.position.data() + 3 * i).cast<double>() - mean;
    covariance += d * d.transpose();
  }
  covariance /= n - 1;
  const Eigen::Matrix3d r =
      Eigen::Quaterniond(q_raw[0], q_raw[1], q_raw[2], q_raw[3]).normalized().toRotationMatrix();
  const Eigen::Vector3d s2(s[0] * s[0], s[1] * s[1], s[2] * s[2]);
  const Eigen::Matrix3d expected = r * s2.asDiagonal() * r.transpose();
  EXPECT_LT((mean - Eigen::Vector3d(1, -2, 3)).norm(), 4 * 0.3 / std::sqrt(n));
  EXPECT_LT((covariance - expected).cwiseAbs().maxCoeff(), 0.03 * 0.09) << covariance;
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(params.log_scale[3 * i], std::log(s[0] / 1.6f), 1e-6f);
  }
}

TEST(Densifier, OpacityResetCapsOpacitiesAndZerosTheirMoments) {
  DensificationOptions options;  // 3DGS schedule: reset every 3000
  Gaussians params = Distinct(3, 0);
  params.opacity_logit = {2.0f, -4.8f, 0.0f};  // o = 0.88, 0.0082, 0.5
  for (int i = 0; i < 3; ++i) SetScale(&params, i, kSmall);
  Adam adam = DistinctAdam(params);
  const Adam adam0 = adam;
  Densifier densifier(options);
  EXPECT_FALSE(densifier.Step(2999, &params, &adam, kExtent).opacity_reset);
  const DensifyResult result = densifier.Step(3000, &params, &adam, kExtent);
  EXPECT_TRUE(result.opacity_reset);
  EXPECT_EQ(result.pruned, 0);
  ASSERT_EQ(params.size(), 3);
  const float capped = std::log(0.01f / 0.99f);
  EXPECT_NEAR(params.opacity_logit[0], capped, 1e-6f);
  EXPECT_EQ(params.opacity_logit[1], -4.8f);  // already below: its exact value kept
  EXPECT_NEAR(params.opacity_logit[2], capped, 1e-6f);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(adam.first_moment().opacity_logit[i], 0.0f);
    EXPECT_EQ(adam.second_moment().opacity_logit[i], 0.0f);
  }
  EXPECT_EQ(adam.first_moment().position, adam0.first_moment().position);
  EXPECT_EQ(adam.second_moment().log_scale, adam0.second_moment().log_scale);
  // No reset at or after stop_iteration, nor when switched off.
  EXPECT_FALSE(densifier.Step(15000, &params, &adam, kExtent).opacity_reset);
  options.opacity_reset_interval = 0;
  Densifier no_reset(options);
  EXPECT_FALSE(no_reset.Step(3000, &params, &adam, kExtent).opacity_reset);
}

TEST(Densifier, FollowsTheSchedule) {
  Gaussians params = Distinct(2, 0);
  Adam adam = DistinctAdam(params);
  Densifier densifier((DensificationOptions()));
  EXPECT_FALSE(densifier.Step(500, &params, &adam, kExtent).densified);  // after start only
  EXPECT_FALSE(densifier.Step(550, &params, &adam, kExtent).densified);
  EXPECT_TRUE(densifier.Step(600, &params, &adam, kExtent).densified);
  EXPECT_TRUE(densifier.Step(14900, &params, &adam, kExtent).densified);
  EXPECT_FALSE(densifier.Step(15000, &params, &adam, kExtent).densified);
}

TEST(Densifier, IsDeterministicForASeed) {
  auto run = [](std::uint64_t seed) {
    Gaussians params = Distinct(6, 1);
    for (int i = 0; i < 6; ++i) SetScale(&params, i, i % 2 == 0 ? kSmall : kLarge);
    Adam adam = DistinctAdam(params);
    DensificationOptions options = EveryIteration();
    options.seed = seed;
    Densifier densifier(options);
    for (int iteration = 1; iteration <= 3; ++iteration) {
      std::vector<float> grads(static_cast<std::size_t>(params.size()), 0.001f);
      const View view = MakeView(grads, grads);
      densifier.AccumulateStats(view.grads, view.radius, kWidth, kHeight);
      densifier.Step(iteration, &params, &adam, kExtent);
    }
    return params;
  };
  const Gaussians a = run(5);
  const Gaussians b = run(5);
  const Gaussians c = run(6);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_GT(a.size(), 6);
  EXPECT_EQ(std::memcmp(a.position.data(), b.position.data(), a.position.size() * 4), 0);
  EXPECT_EQ(a.log_scale, b.log_scale);
  ASSERT_EQ(a.size(), c.size());
  EXPECT_NE(a.position, c.position);
}

TEST(DensificationOps, PruneByOpacityKeepsEverythingAligned) {
  Gaussians params = Distinct(4, 1);
  params.opacity_logit = {-6.0f, 0.0f, -7.0f, 1.0f};  // o = 0.0025, 0.5, 0.0009, 0.73
  Adam adam = DistinctAdam(params);
  const Gaussians params0 = params;
  const Adam adam0 = adam;
  DensificationStats stats;
  stats.Reset(4);
  for (int i = 0; i < 4; ++i) stats.count[static_cast<std::size_t>(i)] = 10 + i;
  EXPECT_EQ(PruneByOpacity(0.005f, &params, &adam, &stats), 2);
  ASSERT_EQ(params.size(), 2);
  ExpectSurvivor(params, adam, 0, params0, adam0, 1);
  ExpectSurvivor(params, adam, 1, params0, adam0, 3);
  EXPECT_EQ(stats.count, (std::vector<std::int32_t>{11, 13}));
  EXPECT_EQ(PruneByOpacity(0.005f, &params, &adam, &stats), 0);
}

TEST(DensificationOps, AppendedGaussiansStartWithZeroState) {
  Gaussians params = Distinct(2, 3);
  Adam adam = DistinctAdam(params);
  const Adam adam0 = adam;
  DensificationStats stats;
  stats.Reset(2);
  stats.count = {4, 5};
  const Gaussians fresh = Distinct(3, 3);
  AppendGaussians(fresh, &params, &adam, &stats);
  ASSERT_EQ(params.size(), 5);
  ASSERT_EQ(adam.second_moment().size(), 5);
  EXPECT_EQ(stats.count, (std::vector<std::int32_t>{4, 5, 0, 0, 0}));
  for (int i = 0; i < 3; ++i) {
    ExpectRowEqual(params, 2 + i, fresh, i, "appended");
    ExpectZeroMoments(adam, 2 + i);
  }
  ExpectRowEqual(adam.first_moment(), 1, adam0.first_moment(), 1, "old moments");
  // A fresh optimizer (no moments yet) gets zero moments for every row.
  Adam fresh_adam(AdamOptions(), kExtent);
  AppendGaussians(fresh, &params, &fresh_adam, nullptr);
  EXPECT_EQ(fresh_adam.first_moment().size(), 8);
  // Misaligned statistics are a bug.
  DensificationStats wrong;
  wrong.Reset(3);
  EXPECT_THROW(AppendGaussians(fresh, &params, &fresh_adam, &wrong), InternalError);
}

}  // namespace
}  // namespace mgso::splat
