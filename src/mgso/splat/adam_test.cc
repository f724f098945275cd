#include "mgso/splat/adam.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/util/error.h"
#include "mgso/util/random.h"

namespace mgso::splat {
namespace {

// Uniform in [lo, hi) from a seeded generator.
float Uniform(SplitMix64& rng, float lo, float hi) {
  const double u = rng.Uniform();
  return lo + static_cast<float>(u) * (hi - lo);
}

Gaussians RandomGaussians(int n, int degree, SplitMix64& rng, float lo = -1.0f, float hi = 1.0f) {
  Gaussians g = Gaussians::Zeros(n, degree);
  for (int p = 0; p < kNumParams; ++p) {
    for (float& x : g.Data(static_cast<Param>(p))) x = Uniform(rng, lo, hi);
  }
  return g;
}

// Textbook Adam in double for one scalar, as the reference.
struct ScalarAdam {
  double m = 0, v = 0;
  int t = 0;
  double Step(double param, double grad, double lr, double beta1, double beta2, double eps) {
    ++t;
    m = beta1 * m + (1 - beta1) * grad;
    v = beta2 * v + (1 - beta2) * grad * grad;
    const double m_hat = m / (1 - std::pow(beta1, t));
    const double v_hat = v / (1 - std::pow(beta2, t));
    return param - lr * m_hat / (std::sqrt(v_hat) + eps);
  }
};

double RateOf(const AdamOptions& o, Param p, double position_lr) {
  switch (p) {
    case Param::kPosition:
      return position_lr;
    case Param::kLogScale:
      return o.log_scale_lr;
    case Param::kRotation:
      return o.rotation_lr;
    case Param::kOpacity:
      return o.opacity_lr;
    case Param::kColor:
      return o.color_lr;
    case Param::kShRest:
      return o.sh_rest_lr;
  }
  return 0;
}

TEST(AdamOptions, DefaultsAreThe3dgsRates) {
  const AdamOptions o;
  EXPECT_DOUBLE_EQ(o.position_lr_init, 0.00016);
  EXPECT_DOUBLE_EQ(o.position_lr_final, 0.0000016);
  EXPECT_EQ(o.position_lr_steps, 30000);
  EXPECT_DOUBLE_EQ(o.color_lr, 0.0025);
  EXPECT_DOUBLE_EQ(o.sh_rest_lr, 0.0025 / 20);
  EXPECT_DOUBLE_EQ(o.opacity_lr, 0.05);
  EXPECT_DOUBLE_EQ(o.log_scale_lr, 0.005);
  EXPECT_DOUBLE_EQ(o.rotation_lr, 0.001);
  EXPECT_DOUBLE_EQ(o.eps, 1e-15);
  EXPECT_NO_THROW(o.Validate());
}

TEST(AdamOptions, ValidateNamesTheField) {
  AdamOptions o;
  o.beta1 = 1.0;
  try {
    o.Validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("splat.adam.beta1"), std::string::npos) << e.what();
  }
  o = AdamOptions();
  o.position_lr_final = 0;
  EXPECT_THROW(o.Validate(), InputError);
  o = AdamOptions();
  o.opacity_lr = -1;
  EXPECT_THROW(o.Validate(), InputError);
  o = AdamOptions();
  o.position_lr_steps = 0;
  EXPECT_THROW(o.Validate(), InputError);
  o = AdamOptions();
  o.eps = 0;
  EXPECT_THROW((Adam(o, 1.0f)), InputError);
}

TEST(Adam, PositionScheduleEndpointsScaleWithExtent) {
  const float extent = 4.0f;
  const Adam adam(AdamOptions(), extent);
  EXPECT_FLOAT_EQ(adam.PositionLearningRate(0), 0.00016f * extent);
  EXPECT_FLOAT_EQ(adam.PositionLearningRate(30000), 0.0000016f * extent);
  // Constant outside the schedule.
  EXPECT_FLOAT_EQ(adam.PositionLearningRate(100000), 0.0000016f * extent);
  EXPECT_FLOAT_EQ(adam.PositionLearningRate(-5), 0.00016f * extent);
  // Log-linear: the midpoint is the geometric mean.
  EXPECT_NEAR(adam.PositionLearningRate(15000), std::sqrt(0.00016 * 0.0000016) * double{extent},
              1e-10);
  // Monotone decreasing.
  for (int step = 0; step < 30000; step += 1000) {
    EXPECT_GT(adam.PositionLearningRate(step), adam.PositionLearningRate(step + 1000));
  }
}

TEST(Adam, FirstStepMovesEachParameterByItsRate) {
  // At t = 1 the bias-corrected update is lr · g / |g| = lr · sign(g).
  SplitMix64 rng(7);
  Gaussians params = RandomGaussians(5, 3, rng);
  const Gaussians before = params;
  Gaussians grads = RandomGaussians(5, 3, rng, 0.5f, 2.0f);
  const AdamOptions options;
  Adam adam(options, 2.5f);
  adam.Step(&params, grads);
  EXPECT_EQ(adam.step(), 1);
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    const double lr = RateOf(options, param, 0.00016 * 2.5);
    for (std::size_t k = 0; k < params.Data(param).size(); ++k) {
      // 1e-6: a few float ulps of parameters up to 2 in magnitude.
      EXPECT_NEAR(before.Data(param)[k] - params.Data(param)[k], lr, 1e-6)
          << "param " << p << " value " << k;
    }
  }
}

TEST(Adam, MatchesAScalarReference) {
  SplitMix64 rng(11);
  Gaussians params = RandomGaussians(4, 1, rng);
  Gaussians reference = params;
  AdamOptions options;
  options.position_lr_steps = 10;  // so that the schedule moves within the test
  const float extent = 3.0f;
  Adam adam(options, extent);
  std::vector<std::vector<ScalarAdam>> scalar(kNumParams);
  for (int p = 0; p < kNumParams; ++p) scalar[p].resize(params.Data(static_cast<Param>(p)).size());

  for (int step = 0; step < 25; ++step) {
    // Gradients of changing sign and magnitude, some tiny, some zero.
    Gaussians grads = RandomGaussians(4, 1, rng, -3.0f, 3.0f);
    grads.color[0] = 0.0f;
    grads.rotation[1] = 1e-9f;
    const double position_lr = adam.PositionLearningRate(step);
    adam.Step(&params, grads);
    for (int p = 0; p < kNumParams; ++p) {
      const auto param = static_cast<Param>(p);
      for (std::size_t k = 0; k < params.Data(param).size(); ++k) {
        reference.Data(param)[k] = static_cast<float>(scalar[p][k].Step(
            reference.Data(param)[k], grads.Data(param)[k], RateOf(options, param, position_lr),
            options.beta1, options.beta2, options.eps));
      }
    }
  }
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    for (std::size_t k = 0; k < params.Data(param).size(); ++k) {
      EXPECT_NEAR(params.Data(param)[k], reference.Data(param)[k], 2e-6f)
          << "param " << p << " value " << k;
      EXPECT_NEAR(adam.first_moment().Data(param)[k], scalar[p][k].m,
                  1e-5 * std::abs(scalar[p][k].m) + 1e-7);
      EXPECT_NEAR(adam.second_moment().Data(param)[k], scalar[p][k].v,
                  1e-5 * scalar[p][k].v + 1e-7);
    }
  }
}

TEST(Adam, ConvergesOnAQuadratic) {
  // L = ½ Σ w (p − target)², ∂L/∂p = w (p − target), with weights of very different size
  // (Adam is invariant to them).
  SplitMix64 rng(3);
  const Gaussians target = RandomGaussians(6, 2, rng);
  Gaussians params = Gaussians::Zeros(6, 2);
  AdamOptions options;
  options.position_lr_init = 0.05;
  options.position_lr_final = 0.0005;
  options.position_lr_steps = 2000;
  options.color_lr = options.sh_rest_lr = options.opacity_lr = options.log_scale_lr =
      options.rotation_lr = 0.01;
  Adam adam(options, 1.0f);
  Gaussians grads = Gaussians::ZerosLike(params);
  for (int step = 0; step < 4000; ++step) {
    for (int p = 0; p < kNumParams; ++p) {
      const auto param = static_cast<Param>(p);
      const float weight = p % 2 == 0 ? 100.0f : 0.01f;
      for (std::size_t k = 0; k < params.Data(param).size(); ++k) {
        grads.Data(param)[k] = weight * (params.Data(param)[k] - target.Data(param)[k]);
      }
    }
    adam.Step(&params, grads);
  }
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    for (std::size_t k = 0; k < params.Data(param).size(); ++k) {
      EXPECT_NEAR(params.Data(param)[k], target.Data(param)[k], 0.02) << "param " << p;
    }
  }
}

// On a pool the arrays are updated in chunks; every element is updated alone, so the
// result is the same bit for bit (arrays longer than a chunk, and of every pool kind).
TEST(Adam, PoolGivesTheSameStepsBitForBit) {
  SplitMix64 rng(11);
  const Gaussians start = RandomGaussians(20000, 1, rng);
  std::vector<Gaussians> grads;
  for (int s = 0; s < 3; ++s) grads.push_back(RandomGaussians(20000, 1, rng));
  auto run = [&](ThreadPool* pool) {
    Gaussians params = start;
    Adam adam(AdamOptions(), 2.0f);
    for (const Gaussians& g : grads) adam.Step(&params, g, pool);
    return params;
  };
  const Gaussians serial = run(nullptr);
  ThreadPool tbb(2), own(3, "nice19");
  for (ThreadPool* pool : {&tbb, &own}) {
    const Gaussians pooled = run(pool);
    for (int p = 0; p < kNumParams; ++p) {
      const auto param = static_cast<Param>(p);
      EXPECT_EQ(pooled.Data(param), serial.Data(param)) << "param " << p;
    }
  }
}

TEST(Adam, MomentsFollowRowOperations) {
  SplitMix64 rng(5);
  Gaussians params = RandomGaussians(3, 0, rng);
  Adam adam(AdamOptions(), 1.0f);
  adam.Step(&params, RandomGaussians(3, 0, rng));
  const Gaussians m = adam.first_moment();
  const Gaussians v = adam.second_moment();
  // Remove row 1, append a row: the moments follow, the new row at zero.
  const std::vector<std::uint8_t> keep = {1, 0, 1};
  params.Compact(keep);
  adam.Compact(keep);
  const Gaussians copy = params;
  params.AppendRow(copy, 0);
  adam.AppendZeros(1);
  ASSERT_EQ(adam.first_moment().size(), 3);
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    const std::size_t d = static_cast<std::size_t>(params.Dims(param));
    for (std::size_t k = 0; k < d; ++k) {
      EXPECT_EQ(adam.first_moment().Data(param)[k], m.Data(param)[k]);
      EXPECT_EQ(adam.first_moment().Data(param)[d + k], m.Data(param)[2 * d + k]);
      EXPECT_EQ(adam.second_moment().Data(param)[d + k], v.Data(param)[2 * d + k]);
      EXPECT_EQ(adam.first_moment().Data(param)[2 * d + k], 0.0f);
      EXPECT_EQ(adam.second_moment().Data(param)[2 * d + k], 0.0f);
    }
  }
  EXPECT_NO_THROW(adam.Step(&params, Gaussians::ZerosLike(params)));
  EXPECT_EQ(adam.step(), 2);  // row operations leave the counter alone
}

TEST(Adam, ZeroMomentsTouchesOneParameter) {
  SplitMix64 rng(9);
  Gaussians params = RandomGaussians(4, 0, rng);
  Adam adam(AdamOptions(), 1.0f);
  adam.Step(&params, RandomGaussians(4, 0, rng));
  const Gaussians m = adam.first_moment();
  adam.ZeroMoments(Param::kOpacity);
  for (float x : adam.first_moment().opacity_logit) EXPECT_EQ(x, 0.0f);
  for (float x : adam.second_moment().opacity_logit) EXPECT_EQ(x, 0.0f);
  EXPECT_EQ(adam.first_moment().position, m.position);
  EXPECT_EQ(adam.first_moment().color, m.color);
}

TEST(Adam, MisalignedRowsAreABug) {
  SplitMix64 rng(1);
  Gaussians params = RandomGaussians(3, 0, rng);
  Adam adam(AdamOptions(), 1.0f);
  EXPECT_THROW(adam.Step(&params, Gaussians::Zeros(2, 0)), InternalError);
  adam.Step(&params, Gaussians::ZerosLike(params));
  params.AppendZeros(1);  // rows added without the optimizer
  EXPECT_THROW(adam.Step(&params, Gaussians::ZerosLike(params)), InternalError);
  EXPECT_THROW((Adam(AdamOptions(), 0.0f)), InternalError);
}

}  // namespace
}  // namespace mgso::splat
