#pragma once
// Coefficients of the closed-form exp/log maps and Jacobians of SO3, SE3 and Sim3, each stable
// at every angle: where a closed form cancels (θ - sin θ over θ³ and the like) it is replaced
// by its Taylor series below a threshold at which the dropped terms are under 1e-16 relative.
//
// The coefficients multiply powers of hat(ω), whose size is θ^k; the closed forms are used
// down to angles where their cancellation error, times θ^k, is still at rounding level.

#include <cmath>
#include <limits>

namespace mgso::internal {

// c0 + c1 x + c2 x² + ..., with the coefficients given in double and rounded once to T.
template <typename T>
T Horner(T /*x*/, double c0) {
  return T(c0);
}
template <typename T, typename... Rest>
T Horner(T x, double c0, Rest... rest) {
  return T(c0) + x * Horner(x, rest...);
}

// Below this angle only divisions by θ are at risk (0/0), not cancellation: three terms of the
// series are exact to (1e-4)^6 / 5040.
template <typename T>
constexpr T kTinyAngle = T(1e-4);

// A(θ) = sin θ / θ = Σ (-1)^k θ^2k / (2k+1)!.
template <typename T>
T SinOverTheta(T theta) {
  using std::sin;
  if (theta < kTinyAngle<T>) return Horner(theta * theta, 1.0, -1.0 / 6.0, 1.0 / 120.0);
  return sin(theta) / theta;
}

// B(θ) = (1 - cos θ) / θ² = ½ (sin(θ/2) / (θ/2))², the half-angle form that does not cancel.
template <typename T>
T OneMinusCosOverTheta2(T theta) {
  const T a = SinOverTheta(theta / T(2));
  return T(0.5) * a * a;
}

// C(θ) = (θ - sin θ) / θ³ = Σ (-1)^k θ^2k / (2k+3)!.
template <typename T>
T ThetaMinusSinOverTheta3(T theta) {
  using std::sin;
  constexpr T kSeriesAngle = T(0.1);  // θ^10/13! < 2e-20 here.
  if (theta < kSeriesAngle) {
    return Horner(theta * theta, 1.0 / 6.0, -1.0 / 120.0, 1.0 / 5040.0, -1.0 / 362880.0,
                  1.0 / 39916800.0);
  }
  return (theta - sin(theta)) / (theta * theta * theta);
}

// D(θ) = (1 - (θ/2) cot(θ/2)) / θ² = 1/θ² - (1 + cos θ) / (2 θ sin θ), the Φ² coefficient of
// the inverse SO3 Jacobians (Barfoot, State Estimation for Robotics, ch. 7). The half-angle
// form stays finite at θ = π, where D = 1/π²; it is singular at θ = 2π, as the map is.
// Series from x cot x = Σ (-1)^n B_2n (2x)^2n / (2n)!.
template <typename T>
T InverseJacobianCoefficient(T theta) {
  using std::cos;
  using std::sin;
  constexpr T kSeriesAngle = T(0.1);
  if (theta < kSeriesAngle) {
    return Horner(theta * theta, 1.0 / 12.0, 1.0 / 720.0, 1.0 / 30240.0, 1.0 / 1209600.0,
                  1.0 / 47900160.0);
  }
  const T half = theta / T(2);
  return (T(1) - half * cos(half) / sin(half)) / (theta * theta);
}

// The second coefficient of the SE3 Q block (Barfoot, ch. 7):
// (θ² + 2 cos θ - 2) / (2θ⁴) = (½ - B) / θ² = Σ (-1)^k θ^2k / (2k+4)!.
template <typename T>
T SE3QCoefficient2(T theta) {
  constexpr T kSeriesAngle = T(0.1);
  if (theta < kSeriesAngle) {
    return Horner(theta * theta, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0, -1.0 / 3628800.0,
                  1.0 / 479001600.0);
  }
  return (T(0.5) - OneMinusCosOverTheta2(theta)) / (theta * theta);
}

// The third coefficient of the SE3 Q block (Barfoot, ch. 7):
// (2θ - 3 sin θ + θ cos θ) / (2θ⁵) = (3C - B) / (2θ²) = Σ (-1)^k (k+1) θ^2k / (2k+5)!.
// Its closed form cancels more than the others (the error grows as eps/θ⁴, 1e-12 relative at
// θ = 0.3), so the series is used up to θ = 1, with enough terms to be exact there.
template <typename T>
T SE3QCoefficient3(T theta) {
  constexpr T kSeriesAngle = T(1);  // 9 θ^16 / 21! < 2e-19 here.
  if (theta < kSeriesAngle) {
    return Horner(theta * theta, 1.0 / 120.0, -1.0 / 2520.0, 1.0 / 120960.0, -1.0 / 9979200.0,
                  1.0 / 1245404160.0, -1.0 / 217945728000.0, 1.0 / 50812489728000.0,
                  -1.0 / 15205637551104000.0);
  }
  return (T(3) * ThetaMinusSinOverTheta3(theta) - OneMinusCosOverTheta2(theta)) /
         (T(2) * theta * theta);
}

// W = a I + b Ω + c Ω², Ω = hat(ω), θ = |ω|, is the matrix that maps the Sim3 tangent's υ to
// the translation: W = Σ (σI + Ω)^n / (n+1)! = ∫₀¹ e^{sσ} R(sω) ds. With z = σ + iθ,
// ∫₀¹ e^{sz} ds = (e^z - 1) / z gives I_c + i I_s (the cosine and sine integrals), and
//   a = (e^σ - 1) / σ,   b = I_s / θ,   c = (a - I_c) / θ².
// b and c are accurate as they enter W (times θ and θ²), not on their own for tiny θ.
template <typename T>
struct Sim3WCoefficients {
  T a;
  T b;
  T c;
};

template <typename T>
Sim3WCoefficients<T> ComputeSim3WCoefficients(T sigma, T theta) {
  using std::abs;
  using std::exp;
  using std::expm1;
  using std::sin;
  Sim3WCoefficients<T> w;
  const T expm1_sigma = expm1(sigma);  // e^σ - 1 without cancellation.
  w.a = abs(sigma) < std::numeric_limits<T>::epsilon() ? T(1) + sigma / T(2) : expm1_sigma / sigma;

  // Below this θ the θ → 0 limits b₀ = ∫ s e^{sσ} ds and c₀ = ∫ s²/2 e^{sσ} ds are exact to
  // θ², which is far below rounding once multiplied by Ω and Ω².
  constexpr T kZeroAngle = T(1e-10);
  if (theta < kZeroAngle) {
    constexpr T kSeriesSigma = T(1e-2);  // σ^5 / 840 < 2e-13, times θ < 1e-10.
    if (abs(sigma) < kSeriesSigma) {
      // b₀ = Σ σ^n / (n! (n+2)), c₀ = Σ σ^n / (2 n! (n+3)).
      w.b = Horner(sigma, 1.0 / 2.0, 1.0 / 3.0, 1.0 / 8.0, 1.0 / 30.0, 1.0 / 144.0);
      w.c = Horner(sigma, 1.0 / 6.0, 1.0 / 8.0, 1.0 / 20.0, 1.0 / 72.0, 1.0 / 336.0);
    } else {
      const T e = exp(sigma);
      const T sigma2 = sigma * sigma;
      w.b = (sigma * e - expm1_sigma) / sigma2;
      w.c = (sigma2 * e - T(2) * sigma * e + T(2) * expm1_sigma) / (T(2) * sigma2 * sigma);
    }
    return w;
  }

  const T e = exp(sigma);
  const T half_sin = sin(theta / T(2));
  // e^σ cos θ - 1 with cos θ - 1 = -2 sin²(θ/2), so that it is accurate near σ = θ = 0.
  const T e_cos_minus_1 = expm1_sigma - T(2) * e * half_sin * half_sin;
  const T e_sin = e * sin(theta);
  const T r2 = sigma * sigma + theta * theta;
  const T i_c = (sigma * e_cos_minus_1 + theta * e_sin) / r2;
  const T i_s = (sigma * e_sin - theta * e_cos_minus_1) / r2;
  w.b = i_s / theta;
  w.c = (w.a - i_c) / (theta * theta);
  return w;
}

}  // namespace mgso::internal
