#pragma once
// Least-squares alignment of corresponding point sets (Umeyama, Least-Squares Estimation of
// Transformation Parameters Between Two Point Patterns, PAMI 1991), as used to align an
// estimated trajectory to ground truth before ATE: target ≈ T source.

#include <optional>

#include <Eigen/Core>

#include "mgso/geometry/sim3.h"

namespace mgso {

enum class AlignmentType {
  kSim3,  // scale, rotation and translation (monocular: scale is unobservable)
  kSE3,   // rotation and translation, scale fixed to 1
  kNone,  // the identity
};

struct Alignment {
  Sim3d transform;  // target ≈ transform * source
  double rmse = 0;  // sqrt(mean |target_i - transform * source_i|²)
};

// The transform T minimizing Σ |target_i - T source_i|² over the group that `type` names.
// Returns std::nullopt when there are no points or, unless type is kNone, when the problem has
// no unique solution: fewer than 3 points, or either set collinear (or all one point).
// Throws std::invalid_argument when the sets differ in size or hold a non-finite value.
std::optional<Alignment> ComputeAlignment(const Eigen::Matrix3Xd& source,
                                          const Eigen::Matrix3Xd& target, AlignmentType type);

// ComputeAlignment without the residual.
std::optional<Sim3d> AlignPoints(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
                                 AlignmentType type);

}  // namespace mgso
