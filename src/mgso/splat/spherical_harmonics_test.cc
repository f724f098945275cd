#include "mgso/splat/spherical_harmonics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/testing/numeric_diff.h"

namespace mgso::splat {
namespace {

using Eigen::VectorXd;

// The DC constant as the templated code uses it in double (kShC0 is a float).
constexpr double kC0 = static_cast<double>(kShC0);

Vec3d RandomDirection(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return Vec3d(normal(rng), normal(rng), normal(rng)).normalized();
}

std::vector<double> RandomCoefficients(std::mt19937& rng, int count, double spread) {
  std::uniform_real_distribution<double> uniform(-spread, spread);
  std::vector<double> c(static_cast<std::size_t>(count));
  for (double& v : c) v = uniform(rng);
  return c;
}

void ExpectShNear(const VectorXd& analytic, const VectorXd& numeric, double tolerance) {
  ASSERT_EQ(analytic.size(), numeric.size());
  const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < analytic.size(); ++i) {
    EXPECT_NEAR(analytic[i], numeric[i], tolerance * scale) << "entry " << i;
  }
}

TEST(SphericalHarmonics, DegreeZeroIsTheDcTermAndNeedsNoDirection) {
  const double f_dc[3] = {0.4, -0.2, -3.0};
  const Vec3d nan_dir = Vec3d::Constant(std::numeric_limits<double>::quiet_NaN());
  const Vec3d rgb = ShColor(0, nan_dir, f_dc, static_cast<const double*>(nullptr));
  EXPECT_DOUBLE_EQ(rgb[0], 0.5 + kC0 * 0.4);
  EXPECT_DOUBLE_EQ(rgb[1], 0.5 - kC0 * 0.2);
  EXPECT_EQ(rgb[2], 0.0);  // clamped
  double v_f_dc[3] = {0.0, 0.0, 0.0};
  const Vec3d v_dir = ShColorVjp(0, nan_dir, f_dc, static_cast<const double*>(nullptr),
                                 Vec3d(1.0, 2.0, 3.0), v_f_dc, static_cast<double*>(nullptr));
  EXPECT_EQ(v_dir, Vec3d::Zero());
  EXPECT_DOUBLE_EQ(v_f_dc[0], kC0 * 1.0);
  EXPECT_DOUBLE_EQ(v_f_dc[1], kC0 * 2.0);
  EXPECT_EQ(v_f_dc[2], 0.0);  // the clamped channel gets no gradient
}

TEST(SphericalHarmonics, BasisAlongTheOpticalAxis) {
  std::array<double, kMaxShBasis> y{};
  ShBasis(3, Vec3d(0.0, 0.0, 1.0), &y);
  for (int k = 0; k < kMaxShBasis; ++k) {
    double expected = 0.0;
    if (k == 0) expected = kC0;
    if (k == 2) expected = kShC1;
    if (k == 6) expected = 2.0 * kShC2[2];
    if (k == 12) expected = 2.0 * kShC3[3];
    EXPECT_NEAR(y[static_cast<std::size_t>(k)], expected, 1e-15) << "Y_" << k;
  }
}

// The real SH are orthonormal on the sphere: a check of every constant and polynomial.
TEST(SphericalHarmonics, BasisIsOrthonormal) {
  constexpr int kSamples = 40000;  // Fibonacci lattice, near-uniform
  std::array<std::array<double, kMaxShBasis>, kMaxShBasis> gram{};
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < kSamples; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / kSamples;
    const double r = std::sqrt(1.0 - z * z);
    const Vec3d dir(r * std::cos(golden * i), r * std::sin(golden * i), z);
    std::array<double, kMaxShBasis> y{};
    ShBasis(3, dir, &y);
    for (std::size_t a = 0; a < kMaxShBasis; ++a) {
      for (std::size_t b = 0; b < kMaxShBasis; ++b) gram[a][b] += y[a] * y[b];
    }
  }
  const double weight = 4.0 * std::numbers::pi / kSamples;
  for (std::size_t a = 0; a < kMaxShBasis; ++a) {
    for (std::size_t b = 0; b < kMaxShBasis; ++b) {
      EXPECT_NEAR(gram[a][b] * weight, a == b ? 1.0 : 0.0, 2e-3) << a << ", " << b;
    }
  }
}

TEST(SphericalHarmonics, BasisVjpMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  for (int degree = 1; degree <= 3; ++degree) {
    const int num_basis = (degree + 1) * (degree + 1);
    // Off the unit sphere too: the basis is differentiated as polynomials in R³.
    const Vec3d dir = 0.8 * RandomDirection(rng);
    std::array<double, kMaxShBasis> weights{};
    const std::vector<double> w = RandomCoefficients(rng, num_basis, 1.0);
    std::copy(w.begin(), w.end(), weights.begin());
    weights[0] = 0.0;
    const auto loss = [&](const VectorXd& x) {
      std::array<double, kMaxShBasis> y{};
      ShBasis<double>(degree, x, &y);
      double sum = 0.0;
      for (std::size_t k = 0; k < kMaxShBasis; ++k) sum += weights[k] * y[k];
      return sum;
    };
    ExpectShNear(ShBasisVjp(degree, dir, weights), testing::NumericGradient(loss, dir), 1e-8);
  }
}

TEST(SphericalHarmonics, ViewDirectionVjpMatchesFiniteDifferences) {
  const Vec3d centre(0.3, -0.2, -1.0);
  const Vec3d position(1.0, 0.5, 2.0);
  const Vec3d v_dir(0.7, -0.4, 1.3);
  EXPECT_NEAR(ViewDirection(position, centre).norm(), 1.0, 1e-15);
  const auto loss = [&](const VectorXd& x) { return v_dir.dot(ViewDirection<double>(x, centre)); };
  ExpectShNear(ViewDirectionVjp(position, centre, v_dir), testing::NumericGradient(loss, position),
               1e-8);
  EXPECT_EQ(ViewDirectionVjp(centre, centre, v_dir), Vec3d::Zero());
}

// Parameters (f_dc, sh_rest, dir) packed as one vector for the finite differences.
struct ShInput {
  int degree;
  std::array<double, 3> f_dc;
  std::vector<double> sh_rest;
  Vec3d dir;

  VectorXd Pack() const {
    std::vector<double> values(f_dc.begin(), f_dc.end());
    values.insert(values.end(), sh_rest.begin(), sh_rest.end());
    values.insert(values.end(), dir.data(), dir.data() + 3);
    return Eigen::Map<const VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  }
  Vec3d Color(const VectorXd& x) const {
    const double* p = x.data();
    return ShColor(degree, Vec3d(x.tail<3>()), p, sh_rest.empty() ? nullptr : p + 3);
  }
};

ShInput RandomShInput(std::mt19937& rng, int degree) {
  ShInput in;
  in.degree = degree;
  const std::vector<double> f_dc = RandomCoefficients(rng, 3, 1.0);
  std::copy(f_dc.begin(), f_dc.end(), in.f_dc.begin());
  in.sh_rest = RandomCoefficients(rng, 3 * ShRestCoefficients(degree), 0.3);
  in.dir = RandomDirection(rng);
  return in;
}

TEST(SphericalHarmonics, ColorVjpMatchesFiniteDifferencesAtEveryDegree) {
  std::mt19937 rng(12);
  for (int degree = 0; degree <= 3; ++degree) {
    for (int trial = 0; trial < 4; ++trial) {
      const ShInput in = RandomShInput(rng, degree);
      const Vec3d raw = ShColorUnclamped(degree, in.dir, in.f_dc.data(), in.sh_rest.data());
      // Keep away from the kink of the clamp, where finite differences are meaningless.
      if ((raw.cwiseAbs().array() < 1e-3).any()) continue;
      const Vec3d v_rgb(0.9, -1.3, 0.6);
      const auto loss = [&](const VectorXd& x) { return v_rgb.dot(in.Color(x)); };
      std::array<double, 3> v_f_dc{};
      std::vector<double> v_sh_rest(in.sh_rest.size(), 0.0);
      const Vec3d v_dir = ShColorVjp(degree, in.dir, in.f_dc.data(), in.sh_rest.data(), v_rgb,
                                     v_f_dc.data(), v_sh_rest.data());
      ShInput grad = in;
      grad.f_dc = v_f_dc;
      grad.sh_rest = v_sh_rest;
      grad.dir = v_dir;
      ExpectShNear(grad.Pack(), testing::NumericGradient(loss, in.Pack()), 1e-8);
    }
  }
}

TEST(SphericalHarmonics, ColorVjpAccumulatesAndRespectsTheClamp) {
  std::mt19937 rng(13);
  ShInput in = RandomShInput(rng, 3);
  in.f_dc = {5.0, -8.0, 5.0};  // channel 1 far below zero: clamped
  const Vec3d rgb = ShColor(3, in.dir, in.f_dc.data(), in.sh_rest.data());
  EXPECT_EQ(rgb[1], 0.0);
  EXPECT_GT(rgb[0], 0.0);
  std::vector<double> v_f_dc(3, 1.0);
  std::vector<double> v_sh_rest(in.sh_rest.size(), 1.0);
  ShColorVjp(3, in.dir, in.f_dc.data(), in.sh_rest.data(), Vec3d(1.0, 1.0, 1.0), v_f_dc.data(),
             v_sh_rest.data());
  EXPECT_DOUBLE_EQ(v_f_dc[0], 1.0 + kC0);  // added to what was there
  EXPECT_EQ(v_f_dc[1], 1.0);               // channel 1: nothing added
  for (std::size_t k = 0; k < v_sh_rest.size() / 3; ++k) EXPECT_EQ(v_sh_rest[3 * k + 1], 1.0);
}

TEST(SphericalHarmonics, ColorVjpThroughThePositionMatchesFiniteDifferences) {
  std::mt19937 rng(14);
  const ShInput in = RandomShInput(rng, 3);
  const Vec3d centre(0.1, 0.2, -2.0);
  const Vec3d position(0.5, -0.3, 1.5);
  const Vec3d v_rgb(0.4, 1.1, -0.8);
  const auto colour_at = [&](const Vec3d& p) {
    return ShColorUnclamped(3, ViewDirection(p, centre), in.f_dc.data(), in.sh_rest.data());
  };
  ASSERT_TRUE((colour_at(position).array() > 1e-3).all());
  const auto loss = [&](const VectorXd& x) { return v_rgb.dot(colour_at(x)); };
  std::vector<double> v_f_dc(3, 0.0);
  std::vector<double> v_sh_rest(in.sh_rest.size(), 0.0);
  const Vec3d dir = ViewDirection(position, centre);
  const Vec3d v_dir =
      ShColorVjp(3, dir, in.f_dc.data(), in.sh_rest.data(), v_rgb, v_f_dc.data(), v_sh_rest.data());
  ExpectShNear(ViewDirectionVjp(position, centre, v_dir), testing::NumericGradient(loss, position),
               1e-8);
}

TEST(SphericalHarmonics, ComputeViewColorsMatchesPerRowEvaluation) {
  Gaussians g = Gaussians::Zeros(4, 2);
  std::mt19937 rng(15);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  for (auto* v : {&g.position, &g.color, &g.sh_rest}) {
    for (float& x : *v) x = uniform(rng);
  }
  const Vec3f centre(0.0f, 0.0f, -3.0f);
  std::vector<float> rgb(12);
  ComputeViewColors(g, centre, rgb);
  const int rest = 3 * ShRestCoefficients(2);
  for (int i = 0; i < 4; ++i) {
    const Vec3f dir = ViewDirection(Vec3f(Eigen::Map<const Vec3f>(&g.position[3 * i])), centre);
    const Vec3f expected = ShColor(2, dir, &g.color[3 * i], &g.sh_rest[rest * i]);
    // (Equal up to rounding: the compiler may contract to FMAs differently per call site.)
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(rgb[3 * i + ch], expected[ch], 1e-6f);
  }
}

}  // namespace
}  // namespace mgso::splat
