#pragma once
// The pieces of DSO's photometric error shared by tracking, tracing and window optimization:
// the 8-pixel residual pattern, the Huber norm and the gradient-dependent weight.

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace mgso::odometry {

// DSO's `staticPattern[8]`: a sparse diamond around the point, (dx, dy) in pixels.
inline constexpr int kPatternSize = 8;
inline constexpr std::array<std::array<int, 2>, kPatternSize> kResidualPattern = {{
    {0, -2},
    {-1, -1},
    {1, -1},
    {-2, 0},
    {0, 0},
    {2, 0},
    {-1, 1},
    {0, 2},
}};
// Pattern pixels lie within this distance of the centre (for border checks).
inline constexpr int kPatternPadding = 2;

// Huber threshold on intensity residuals (setting_huberTH).
inline constexpr float kHuberThreshold = 9.0f;
// c in the gradient weight w = sqrt(c / (c + |∇I|²)) (setting_outlierTHSumComponent = 50²).
inline constexpr float kGradientWeightConstant = 50.0f * 50.0f;

// IRLS weight of the Huber norm: 1 inside the threshold, k/|r| outside.
inline float HuberWeight(float residual, float threshold = kHuberThreshold) {
  const float a = std::abs(residual);
  return a <= threshold ? 1.0f : threshold / a;
}

// Huber energy as DSO writes it: hw·r²·(2 − hw), equal to r² inside and 2k|r| − k² outside.
inline float HuberEnergy(float residual, float threshold = kHuberThreshold) {
  const float hw = HuberWeight(residual, threshold);
  return hw * residual * residual * (2.0f - hw);
}

// Down-weights pixels with strong gradients, whose residuals grow fastest with small
// geometric errors (DSO's residual weighting).
inline float GradientWeight(float squared_gradient, float c = kGradientWeightConstant) {
  return std::sqrt(c / (c + squared_gradient));
}

// Outlier thresholds on a pattern's energy (Σ over its 8 pixels of w²·Huber(r)): immature
// points and the initializer reject above 8·12² (DSO's setting_outlierTH = 12² per pixel);
// window residuals above the keyframes' adaptive threshold (AdaptiveEnergyThreshold).
inline constexpr float kPatternOutlierEnergy = kPatternSize * 12.0f * 12.0f;  // 1152
inline constexpr float kInitialFrameEnergyThreshold = 512.0f;  // before the first estimate
// A residual whose Σ over the pattern of (w·|∇I|)² is below this carries no information.
inline constexpr float kMinWeightedGradientSum = 2.0f;

// DSO's setNewFrameEnergyTH: with x = sqrt(70th percentile of the new keyframe's residual
// energies), TH = (0.5·26 + 0.5·1.5·x)² — halfway between a fixed 26 and 1.5× the typical
// residual, so noisy sequences get a looser threshold. Energies are per residual (pattern).
inline float AdaptiveEnergyThreshold(std::vector<float> energies) {
  if (energies.empty()) return kInitialFrameEnergyThreshold;
  const std::size_t k = static_cast<std::size_t>(0.7 * static_cast<double>(energies.size()));
  std::nth_element(energies.begin(), energies.begin() + std::min(k, energies.size() - 1),
                   energies.end());
  const float x = std::sqrt(energies[std::min(k, energies.size() - 1)]);
  const float th = 0.5f * 26.0f + 0.5f * 1.5f * x;
  return th * th;
}

}  // namespace mgso::odometry
