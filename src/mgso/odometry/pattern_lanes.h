#pragma once
// The 8 pixels of the residual pattern as the 8 float lanes of one SIMD vector (GCC/Clang
// vector extensions, no intrinsics): the initializer, the window residuals, the
// activation's refinement and the epipolar search evaluate a point's whole pattern with
// one division, square root and Huber weight per vector instead of per pixel. Internal to
// the odometry's .cc files.

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#include <Eigen/Core>

#include "mgso/odometry/photometric_residual.h"

// Vectors only pass between inlined functions, so GCC's note on the ABI of vector
// arguments wider than a target's registers does not apply.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace mgso::odometry::lanes {

static_assert(kPatternSize == 8);
typedef float F8 __attribute__((vector_size(kPatternSize * sizeof(float))));
typedef std::int32_t I8 __attribute__((vector_size(kPatternSize * sizeof(std::int32_t))));

// kResidualPattern's columns.
inline constexpr F8 kPatternDu = {0, -1, 1, -2, 0, 2, -1, 0};
inline constexpr F8 kPatternDv = {-2, -1, -1, 0, 0, 0, 1, 2};
constexpr bool PatternLanesMatch() {
  for (int j = 0; j < kPatternSize; ++j) {
    if (kPatternDu[j] != static_cast<float>(kResidualPattern[j][0]) ||
        kPatternDv[j] != static_cast<float>(kResidualPattern[j][1])) {
      return false;
    }
  }
  return true;
}
static_assert(PatternLanesMatch());

inline F8 Splat(float x) { return F8{} + x; }

// A point's per-pattern-pixel values (host intensities, weights) as a vector.
inline F8 Load(const std::array<float, kPatternSize>& values) {
  F8 v;
  std::memcpy(&v, values.data(), sizeof(v));
  return v;
}

// The pattern around host pixel (u, v) at inverse depth ρ mapped by p = M (x, y, 1)ᵀ + t ρ
// (M = K R K⁻¹ and t = K t for pixels out, R K⁻¹ and t for normalized coordinates).
struct PatternPoints {
  F8 x, y, z;
};
inline PatternPoints TransformPattern(const Eigen::Matrix3f& M, const Eigen::Vector3f& t, float u,
                                      float v, float idepth) {
  const F8 pu = u + kPatternDu;
  const F8 pv = v + kPatternDv;
  return {M(0, 0) * pu + (M(0, 1) * pv + (M(0, 2) + t.x() * idepth)),
          M(1, 0) * pu + (M(1, 1) * pv + (M(1, 2) + t.y() * idepth)),
          M(2, 0) * pu + (M(2, 1) * pv + (M(2, 2) + t.z() * idepth))};
}

inline F8 Sqrt(F8 x) {
  F8 y;
  for (int j = 0; j < kPatternSize; ++j) y[j] = std::sqrt(x[j]);  // one vsqrtps
  return y;
}

// HuberWeight per lane: 1 inside the threshold, k/|r| outside.
inline F8 HuberWeights(F8 r, float threshold = kHuberThreshold) {
  const F8 abs_r = r < 0.0f ? -r : r;
  return abs_r > threshold ? threshold / abs_r : Splat(1.0f);
}

inline bool AllLanes(I8 mask) {
  for (int j = 0; j < kPatternSize; ++j) {
    if (mask[j] == 0) return false;
  }
  return true;
}

// The lanes' sum in lane order (as a scalar loop over the pattern adds them).
inline float LaneSum(F8 v) {
  float sum = 0.0f;
  for (int j = 0; j < kPatternSize; ++j) sum += v[j];
  return sum;
}

inline float LaneMax(F8 v) {
  float m = v[0];
  for (int j = 1; j < kPatternSize; ++j) m = v[j] > m ? v[j] : m;
  return m;
}

}  // namespace mgso::odometry::lanes
