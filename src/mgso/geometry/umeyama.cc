#include "mgso/geometry/umeyama.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace mgso {
namespace {

// Points whose second principal spread is below this fraction of the first lie on a line to
// rounding: the rotation about that line is then undetermined.
constexpr double kCollinearRatio = 1e-9;

bool IsCollinear(const Eigen::Matrix3Xd& points) {
  const Eigen::Matrix3Xd centered = points.colwise() - points.rowwise().mean();
  // Singular values of the centred 3xN set, not eigenvalues of its scatter matrix, so that the
  // ratio is resolved down to rounding rather than to its square root.
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centered);
  const Eigen::Vector3d sv = svd.singularValues();
  return !(sv[1] > kCollinearRatio * sv[0]);
}

}  // namespace

std::optional<Alignment> ComputeAlignment(const Eigen::Matrix3Xd& source,
                                          const Eigen::Matrix3Xd& target, AlignmentType type) {
  if (source.cols() != target.cols()) {
    throw std::invalid_argument("AlignPoints: source has " + std::to_string(source.cols()) +
                                " points but target has " + std::to_string(target.cols()));
  }
  if (!source.allFinite() || !target.allFinite()) {
    throw std::invalid_argument("AlignPoints: the points hold a non-finite coordinate");
  }
  if (source.cols() == 0) return std::nullopt;

  Alignment alignment;
  if (type != AlignmentType::kNone) {
    if (source.cols() < 3 || IsCollinear(source) || IsCollinear(target)) return std::nullopt;
    const bool with_scaling = type == AlignmentType::kSim3;
    const Eigen::Matrix4d m = Eigen::umeyama(source, target, with_scaling);
    const Eigen::Matrix3d a = m.topLeftCorner<3, 3>();
    // Without scaling the block is a rotation to rounding; keep the scale exactly 1.
    const double scale = with_scaling ? std::cbrt(a.determinant()) : 1.0;
    if (!(scale > 0.0) || !std::isfinite(scale)) return std::nullopt;
    alignment.transform = Sim3d(scale, SO3d::FromMatrix(a / scale), m.topRightCorner<3, 1>());
  }

  const Sim3d& t = alignment.transform;
  const Eigen::Matrix3Xd transformed =
      ((t.scale() * t.rotation_matrix()) * source).colwise() + t.translation();
  alignment.rmse = std::sqrt((target - transformed).colwise().squaredNorm().mean());
  return alignment;
}

std::optional<Sim3d> AlignPoints(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
                                 AlignmentType type) {
  std::optional<Alignment> alignment = ComputeAlignment(source, target, type);
  if (!alignment) return std::nullopt;
  return alignment->transform;
}

}  // namespace mgso
