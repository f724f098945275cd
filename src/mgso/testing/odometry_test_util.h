#pragma once
// Test fixtures for the odometry: rendered synthetic views with exact depth and pose.
// Test-only (links mgso::synth).

#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "mgso/image/convert.h"
#include "mgso/image/depth_map.h"
#include "mgso/odometry/front_end/frame.h"
#include "mgso/odometry/front_end/reference_depth.h"
#include "mgso/synth/sequence.h"

namespace mgso::odometry::testing {

struct SyntheticView {
  std::shared_ptr<PreparedFrame> frame;
  ImageF depth;  // metres, 0 where invalid
  SE3d world_from_cam;
};

class SyntheticScene {
 public:
  explicit SyntheticScene(const std::string& scene = "room", int width = 640, int height = 480,
                          int frames = 300) {
    synth::SynthOptions options;
    options.scene = scene;
    options.width = width;
    options.height = height;
    options.frames = frames;
    generator_ =
        std::make_unique<synth::SequenceGenerator>(options, synth::RenderCacheFromEnvironment());
  }

  const PinholeCamera& camera() const { return generator_->camera(); }
  SE3d TrajectoryPose(int index) const { return generator_->ground_truth()[index].world_from_cam; }

  // Renders the scene at a pose; `gain`/`offset` apply a brightness change a·I + b to the
  // float intensities (no clipping).
  SyntheticView View(const SE3d& world_from_cam, float gain = 1.0f, float offset = 0.0f,
                     int id = 0) const {
    const synth::RenderedFrame rendered = generator_->RenderClean(world_from_cam);
    ImageF gray = RgbToGray(rendered.rgb);
    for (std::size_t i = 0; i < gray.num_values(); ++i) {
      gray.data()[i] = gain * gray.data()[i] + offset;
    }
    SyntheticView view;
    view.frame = std::make_shared<PreparedFrame>();
    view.frame->id = id;
    view.frame->rgb = rendered.rgb;
    view.frame->pyramid = BuildFramePyramid(gray, camera());
    view.frame->world_from_cam = world_from_cam;
    view.depth = rendered.depth;
    view.world_from_cam = world_from_cam;
    return view;
  }

 private:
  std::unique_ptr<synth::SequenceGenerator> generator_;
};

// Angle of the relative rotation between two poses, in degrees.
inline double RotationErrorDeg(const SE3d& a, const SE3d& b) {
  return (a.rotation().Inverse() * b.rotation()).Log().norm() * 180.0 / std::numbers::pi;
}

// A smooth analytic image for Jacobian tests: low frequencies, so that the bilinear
// surface's slope matches the interpolated central-difference gradient to about 1 % and
// finite differences of a residual see the derivative its Jacobian uses. `phase` shifts the
// pattern, so two images of it differ smoothly.
inline ImageF SmoothTestImage(int width, int height, double phase) {
  ImageF image(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image(x, y) = static_cast<float>(
          128.0 + 60.0 * std::sin(0.03 * x + 0.3 + phase) * std::cos(0.025 * y - phase) +
          40.0 * std::sin(0.02 * x - 0.03 * y + 2 * phase));
    }
  }
  return image;
}

// Occlusion edges of a rendered depth map (image/depth_map.h).
using mgso::OnDepthEdge;

// Reference points at the given pixels with their true inverse depth, leaving out pixels on
// occlusion edges.
inline std::vector<ReferencePoint> PointsWithTrueDepth(const SyntheticView& view,
                                                       const std::vector<Eigen::Vector2i>& pixels) {
  std::vector<ReferencePoint> points;
  for (const auto& p : pixels) {
    const float z = view.depth(p.x(), p.y());
    if (!(z > 0.05f) || OnDepthEdge(view.depth, p.x(), p.y())) continue;
    points.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()), 1.0f / z, 1.0f});
  }
  return points;
}

// Replaces the inverse depth of a random `fraction` of the points by a wrong one drawn
// uniformly from [0.2, 2] 1/m (depths 0.5–5 m, the scene's range), at least 30 % away
// from the true value: gross depth outliers as a badly converged map would have.
inline void CorruptDepths(std::vector<ReferencePoint>& points, double fraction, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_real_distribution<float> wrong(0.2f, 2.0f);
  for (auto& p : points) {
    if (u(rng) >= fraction) continue;
    float idepth = wrong(rng);
    while (std::abs(idepth - p.idepth) < 0.3f * p.idepth) idepth = wrong(rng);
    p.idepth = idepth;
  }
}

}  // namespace mgso::odometry::testing
