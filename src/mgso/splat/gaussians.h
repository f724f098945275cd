#pragma once
// The Gaussian map as flat structure-of-arrays: one row per Gaussian in every array, the
// parameters exactly as they are optimized (log-scale, raw quaternion, opacity logit, SH
// coefficients). The same type holds gradients and Adam moments, so that every row
// operation (append, compact, copy) keeps parameters, gradients and moments aligned.
//
// Colour: `color` is the SH DC coefficient f_dc per channel (rgb = 0.5 + C0·f_dc + higher
// bands, clamped at 0), the 3DGS PLY convention; with sh_degree 0 (the MGSO paper's RGB
// colour) there are no higher bands. `sh_rest` holds bands 1..sh_degree per Gaussian,
// coefficient-major: sh_rest[i·3K + 3k + ch] is coefficient k+1 of channel ch (K = (d+1)²−1).
// (The PLY file stores them channel-major; splat_ply converts.)

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "mgso/geometry/se3.h"

namespace mgso::splat {

inline constexpr float kShC0 = 0.28209479177387814f;

// Number of SH coefficients per channel beyond the DC term.
constexpr int ShRestCoefficients(int degree) { return (degree + 1) * (degree + 1) - 1; }

enum class Param : int { kPosition = 0, kLogScale, kRotation, kOpacity, kColor, kShRest };
inline constexpr int kNumParams = 6;

struct Gaussians {
  int sh_degree = 0;                 // 0..3
  std::vector<float> position;       // [N, 3] world
  std::vector<float> log_scale;      // [N, 3] ŝ, s = exp(ŝ)
  std::vector<float> rotation;       // [N, 4] raw quaternion (w, x, y, z), used normalized
  std::vector<float> opacity_logit;  // [N]    ô, o = sigmoid(ô)
  std::vector<float> color;          // [N, 3] f_dc
  std::vector<float> sh_rest;        // [N, 3K] see above; empty at degree 0

  int size() const { return static_cast<int>(opacity_logit.size()); }
  bool empty() const { return opacity_logit.empty(); }

  // Values per row of a parameter (3, 3, 4, 1, 3, 3K).
  int Dims(Param p) const;
  std::vector<float>& Data(Param p);
  const std::vector<float>& Data(Param p) const;

  // n rows of zeros (a zero quaternion too: meant for gradients and moments).
  static Gaussians Zeros(int n, int sh_degree);
  // Same shape as `like`, all zero.
  static Gaussians ZerosLike(const Gaussians& like) { return Zeros(like.size(), like.sh_degree); }
  void SetZero();

  // Appends row `i` of `source` (same sh_degree; another store: inserting from its own
  // arrays would read moved memory).
  void AppendRow(const Gaussians& source, int i);
  // Appends n zero rows.
  void AppendZeros(int n);
  // Keeps the rows with keep[i] != 0, in order.
  void Compact(std::span<const std::uint8_t> keep);
  void Reserve(int n);
};

// Applies a rigid motion of the world to the listed rows: position p → R p + t, rotation
// q → q_R ⊗ q (so the covariance becomes R Σ Rᵀ); scales, opacity and colour unchanged (RGB
// and degree-0 SH do not depend on the view direction; higher SH bands are left as they
// are). For Gaussians that follow the keyframe they were seeded from when its pose changes.
void MoveRows(const SE3d& motion, std::span<const std::int32_t> rows, Gaussians* gaussians);

}  // namespace mgso::splat
