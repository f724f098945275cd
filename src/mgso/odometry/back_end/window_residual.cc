#include "mgso/odometry/back_end/window_residual.h"

#include <algorithm>
#include <cmath>

#include "mgso/image/bilinear.h"
#include "mgso/odometry/pattern_lanes.h"
#include "mgso/odometry/pixel_jacobian.h"

namespace mgso::odometry {

PairPrecalc MakePairPrecalc(const Keyframe& host, const Keyframe& target,
                            const PinholeCamera& camera) {
  PairPrecalc p;
  const SE3d target_from_host = target.cam_from_world() * host.cam_from_world().Inverse();
  const Mat3d K = camera.K();
  p.KRKi = (K * target_from_host.rotation_matrix() * camera.KInverse()).cast<float>();
  p.Kt = (K * target_from_host.translation()).cast<float>();
  const SE3d fej = target.cam_from_world_fej * host.cam_from_world_fej.Inverse();
  p.R_fej = fej.rotation_matrix();
  p.t_fej = fej.translation();
  p.minus_adjoint_fej = -fej.Adjoint();
  const Vec2d rel = RelativeBrightness(host.exposure(), target.exposure(), host.brightness(),
                                       target.brightness());
  p.a_rel = static_cast<float>(rel[0]);
  p.b_rel = static_cast<float>(rel[1]);
  p.a_rel_fej = RelativeBrightness(host.exposure(), target.exposure(), host.brightness_fej,
                                   target.brightness_fej)[0];
  p.b_host_fej = host.brightness_fej.b;
  return p;
}

ResidualState EvaluateResidual(const ActivePoint& point, const Keyframe& host,
                               const Keyframe& target, const PairPrecalc& pair,
                               const PinholeCamera& camera, PointResidual* residual,
                               ResidualLinearization* lin) {
  const ImageGradF& image = target.frame->pyramid.images[0];
  const float w_max = static_cast<float>(image.width() - 3);
  const float h_max = static_cast<float>(image.height() - 3);
  const float idepth = point.idepth;

  // Centre projection at the current state (stored for the tracking reference).
  const Vec3f centre = pair.KRKi * Vec3f(point.u, point.v, 1.0f) + pair.Kt * idepth;
  if (!(centre.z() > 0)) return ResidualState::kOob;
  residual->projected_u = centre.x() / centre.z();
  residual->projected_v = centre.y() / centre.z();
  residual->projected_idepth = idepth / centre.z();
  if (!(residual->projected_idepth > 0)) return ResidualState::kOob;

  // Geometric Jacobians of the centre pixel at the linearization points, shared by the
  // pattern (DSO): d pixel / d (relative pose) and d pixel / d ρ.
  if (lin != nullptr) {
    const Vec3d q = pair.R_fej * camera.Unproject(Vec2d(point.u, point.v)) +
                    pair.t_fej * static_cast<double>(idepth);
    const double inv_z = 1.0 / q.z();
    const double u = q.x() * inv_z;
    const double v = q.y() * inv_z;
    const double rho = static_cast<double>(idepth) * inv_z;
    const double fx = camera.fx;
    const double fy = camera.fy;
    lin->d_pixel_d_pose = PixelFromPoseJacobian(fx, fy, u, v, rho);
    lin->d_pixel_d_idepth << fx * inv_z * (pair.t_fej.x() - pair.t_fej.z() * u),
        fy * inv_z * (pair.t_fej.y() - pair.t_fej.z() * v);
  }

  // The pattern's 8 pixels as the 8 lanes of a vector (pattern_lanes.h); the image is read
  // lane by lane.
  using lanes::F8;
  const lanes::PatternPoints p =
      lanes::TransformPattern(pair.KRKi, pair.Kt, point.u, point.v, idepth);
  const F8 ku = p.x / p.z;
  const F8 kv = p.y / p.z;
  if (!lanes::AllLanes((ku > 1.1f) & (kv > 1.1f) & (ku < w_max) & (kv < h_max))) {
    return ResidualState::kOob;
  }
  F8 intensity, gx, gy;
  for (int j = 0; j < kPatternSize; ++j) {
    float hit[3];
    SampleBilinear(image, ku[j], kv[j], hit);
    if (!std::isfinite(hit[0])) return ResidualState::kOob;
    intensity[j] = hit[0];
    gx[j] = hit[1];
    gy[j] = hit[2];
  }
  const F8 host_weight = lanes::Load(point.weight);
  const F8 r = intensity - (pair.a_rel * lanes::Load(point.color) + pair.b_rel);
  const F8 g2 = gx * gx + gy * gy;
  // The mean of the target's and the host's gradient weights (DSO), w = √(c / (c + |∇I|²)).
  const F8 w =
      0.5f * (lanes::Sqrt(kGradientWeightConstant / (kGradientWeightConstant + g2)) + host_weight);
  const F8 hw = lanes::HuberWeights(r);
  // IRLS: residual and Jacobian rows carry √(Huber weight) · w.
  const F8 s = (hw < 1.0f ? lanes::Sqrt(hw) : lanes::Splat(1.0f)) * w;
  const float energy = lanes::LaneSum(w * w * hw * r * r * (2.0f - hw));
  const float weighted_gradient = lanes::LaneSum(s * s * g2);
  if (lin != nullptr) {
    for (int j = 0; j < kPatternSize; ++j) {
      lin->weight[j] = static_cast<double>(s[j]);
      lin->r[j] = static_cast<double>(s[j] * r[j]);
      lin->gradient(j, 0) = static_cast<double>(s[j] * gx[j]);
      lin->gradient(j, 1) = static_cast<double>(s[j] * gy[j]);
      lin->alpha[j] =
          static_cast<double>(s[j]) * (static_cast<double>(point.color[j]) - pair.b_host_fej);
    }
  }
  residual->energy = energy;
  if (energy > std::max(host.energy_threshold, target.energy_threshold) ||
      weighted_gradient < kMinWeightedGradientSum) {
    return ResidualState::kOutlier;
  }
  return ResidualState::kIn;
}

Eigen::Matrix<double, kPatternSize, kResidualColumns> DenseJacobian(
    const ResidualLinearization& lin, const PairPrecalc& pair) {
  Eigen::Matrix<double, kPatternSize, kResidualColumns> J;
  for (int j = 0; j < kPatternSize; ++j) {
    const Eigen::RowVector2d g = lin.gradient.row(j);
    const Eigen::Matrix<double, 1, 6> j_rel = g * lin.d_pixel_d_pose;
    J.block<1, 6>(j, 0) = j_rel * pair.minus_adjoint_fej;
    J.block<1, 6>(j, 8) = j_rel;
    // r = I_t − a_ht (I_h − b_h) − b_t with a_ht = e^{a_t − a_h} t_t/t_h.
    J(j, 6) = pair.a_rel_fej * lin.alpha[j];    // ∂/∂a_h
    J(j, 7) = pair.a_rel_fej * lin.weight[j];   // ∂/∂b_h
    J(j, 14) = -pair.a_rel_fej * lin.alpha[j];  // ∂/∂a_t
    J(j, 15) = -lin.weight[j];                  // ∂/∂b_t
    J(j, 16) = g.dot(lin.d_pixel_d_idepth);
  }
  return J;
}

}  // namespace mgso::odometry
