#include "mgso/synth/trajectory.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <utility>

#include "mgso/synth/random.h"
#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::synth {
namespace {

constexpr double kDeg = kPi / 180.0;
// Draws are scaled to this fraction of the speed limits, leaving room for the sampling of
// the check to miss a peak.
constexpr double kLimitMargin = 0.92;
// Time samples per frame for the checks.
constexpr int kSamplesPerFrame = 4;
// Hand shake lives in this band (Hz), the tremor of a held camera.
constexpr double kShakeMinHz = 1.0;
constexpr double kShakeMaxHz = 4.0;
constexpr int kShakeComponents = 8;

LoopTrajectory::Harmonic RandomHarmonic(Rng& rng, int k, const Vec3d& amplitude) {
  LoopTrajectory::Harmonic h;
  h.k = k;
  for (int i = 0; i < 3; ++i) {
    const double phase = rng.Uniform(0.0, 2.0 * kPi);
    h.cos_coeff[i] = amplitude[i] * std::cos(phase);
    h.sin_coeff[i] = amplitude[i] * std::sin(phase);
  }
  return h;
}

// Distinct harmonic numbers for the shake band of a loop of `period` seconds.
std::vector<int> ShakeHarmonics(Rng& rng, double period) {
  const int lo = std::max(1, static_cast<int>(std::round(kShakeMinHz * period)));
  const int hi = std::max(lo, static_cast<int>(std::round(kShakeMaxHz * period)));
  std::set<int> ks;
  const int want = std::min(kShakeComponents, hi - lo + 1);
  while (static_cast<int>(ks.size()) < want) ks.insert(rng.UniformInt(lo, hi));
  return {ks.begin(), ks.end()};
}

LoopTrajectory DrawTrajectory(const CameraRegion& region, const TrajectoryOptions& options,
                              double period, Rng& rng, double amplitude_scale) {
  const int laps = std::max(1, static_cast<int>(std::round(period / options.lap_s)));
  std::vector<LoopTrajectory::Harmonic> position;
  const Vec3d range = region.half_range * amplitude_scale;
  // The main walk: the lap harmonic and two overtones with falling amplitudes.
  const double weights[3] = {1.0, 0.45, 0.25};
  for (int j = 0; j < 3; ++j) {
    const Vec3d amplitude(range.x() * rng.Uniform(0.35, 0.8) * weights[j],
                          range.y() * rng.Uniform(0.35, 0.8) * weights[j],
                          range.z() * rng.Uniform(0.3, 1.0) * weights[j]);
    position.push_back(RandomHarmonic(rng, (j + 1) * laps, amplitude));
  }
  if (laps > 1) {  // a slow drift, so that the laps are not identical
    position.push_back(RandomHarmonic(rng, 1, 0.3 * range));
    position.push_back(RandomHarmonic(rng, 2, 0.15 * range));
  }
  // Long loops also turn around the room: at most one turn per 30 s.
  const double turns = std::floor(period / 30.0);
  std::vector<LoopTrajectory::Harmonic> angles;
  const double yaw_swing = (turns > 0 ? rng.Uniform(15.0, 30.0) : rng.Uniform(25.0, 50.0)) * kDeg;
  angles.push_back(RandomHarmonic(
      rng, laps, Vec3d(yaw_swing, rng.Uniform(3.0, 8.0) * kDeg, rng.Uniform(1.0, 3.0) * kDeg)));
  angles.push_back(RandomHarmonic(
      rng, 2 * laps, Vec3d(rng.Uniform(0.1, 0.25) * yaw_swing, rng.Uniform(1.0, 3.0) * kDeg, 0.0)));
  angles.push_back(RandomHarmonic(rng, 3 * laps, Vec3d(0.0, 0.0, rng.Uniform(0.5, 1.5) * kDeg)));
  // Hand shake: each component's amplitude is such that the sum has the requested rms.
  const std::vector<int> shake_ks = ShakeHarmonics(rng, period);
  const double per_component = std::sqrt(2.0 / static_cast<double>(shake_ks.size()));
  for (const int k : shake_ks) {
    position.push_back(RandomHarmonic(
        rng, k, Vec3d::Constant(options.shake_m * per_component * rng.Uniform(0.5, 1.5))));
    angles.push_back(RandomHarmonic(
        rng, k, Vec3d::Constant(options.shake_deg * kDeg * per_component * rng.Uniform(0.5, 1.5))));
  }
  const Vec3d base_angles(
      (region.yaw_deg + rng.Uniform(-region.yaw_spread_deg, region.yaw_spread_deg)) * kDeg,
      region.pitch_deg * kDeg, 0.0);
  return LoopTrajectory(period, region.centre, std::move(position), base_angles, turns,
                        std::move(angles));
}

double AngularSpeed(const LoopTrajectory& trajectory, double t, double dt) {
  const SO3d a = trajectory.WorldFromCam(t).rotation();
  const SO3d b = trajectory.WorldFromCam(t + dt).rotation();
  return (a.Inverse() * b).Log().norm() / dt;
}

// Scales the draw until it stays in the region and within the speed limits.
void FitToLimits(LoopTrajectory& trajectory, const CameraRegion& region,
                 const TrajectoryOptions& options, int samples) {
  const double period = trajectory.period();
  const double dt = period / samples;
  Vec3d max_offset = Vec3d::Zero();
  for (int i = 0; i < samples; ++i) {
    max_offset = max_offset.cwiseMax((trajectory.Position(i * dt) - region.centre).cwiseAbs());
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (max_offset[axis] > region.half_range[axis]) {
      trajectory.ScalePositionAxis(axis, region.half_range[axis] / max_offset[axis]);
    }
  }
  const double speed_limit = kLimitMargin * options.max_speed_m_s;
  const double angular_limit = kLimitMargin * options.max_angular_speed_deg_s * kDeg;
  if (2.0 * kPi * trajectory.turns() / period > 0.5 * angular_limit) trajectory.set_turns(0.0);
  for (int iteration = 0; iteration < 8; ++iteration) {
    double speed = 0.0;
    double angular = 0.0;
    for (int i = 0; i < samples; ++i) {
      speed = std::max(speed, trajectory.Velocity(i * dt).norm());
      angular = std::max(angular, AngularSpeed(trajectory, i * dt, 0.25 * dt));
    }
    if (speed <= speed_limit && angular <= angular_limit) return;
    if (speed > speed_limit) trajectory.ScalePosition(speed_limit / speed);
    if (angular > angular_limit) trajectory.ScaleAngles(angular_limit / angular);
  }
}

bool SatisfiesScene(const LoopTrajectory& trajectory, const Scene& scene,
                    const TrajectoryOptions& options, int samples) {
  const double dt = trajectory.period() / samples;
  for (int i = 0; i < samples; ++i) {
    const SE3d pose = trajectory.WorldFromCam(i * dt);
    if (scene.Clearance(pose.translation()) < options.min_clearance_m) return false;
    const Vec3d axis = pose.rotation_matrix().col(2);
    if (scene.Intersect({pose.translation(), axis}, 1e-9, options.min_view_depth_m)) return false;
  }
  return true;
}

}  // namespace

void TrajectoryOptions::Validate() const {
  Require(max_speed_m_s > 0.0, "trajectory.max_speed_m_s", "must be positive");
  Require(max_angular_speed_deg_s > 0.0, "trajectory.max_angular_speed_deg_s", "must be positive");
  Require(min_clearance_m >= 0.0, "trajectory.min_clearance_m", "must be >= 0");
  Require(min_view_depth_m >= 0.0, "trajectory.min_view_depth_m", "must be >= 0");
  Require(shake_m >= 0.0 && shake_m <= 0.05, "trajectory.shake_m", "must be in [0, 0.05]");
  Require(shake_deg >= 0.0 && shake_deg <= 5.0, "trajectory.shake_deg", "must be in [0, 5]");
  Require(lap_s > 0.0, "trajectory.lap_s", "must be positive");
  Require(max_attempts >= 1, "trajectory.max_attempts", "must be at least 1");
}

LoopTrajectory::LoopTrajectory(double period_s, const Vec3d& centre, std::vector<Harmonic> position,
                               const Vec3d& base_angles, double turns, std::vector<Harmonic> angles)
    : period_(period_s),
      centre_(centre),
      position_(std::move(position)),
      base_angles_(base_angles),
      turns_(turns),
      angles_(std::move(angles)) {
  MGSO_CHECK(period_s > 0.0, "trajectory period must be positive");
}

namespace {

Vec3d SumHarmonics(const std::vector<LoopTrajectory::Harmonic>& harmonics, double omega, double t) {
  Vec3d sum = Vec3d::Zero();
  for (const auto& h : harmonics) {
    const double a = h.k * omega * t;
    sum += h.cos_coeff * std::cos(a) + h.sin_coeff * std::sin(a);
  }
  return sum;
}

Vec3d SumHarmonicsDerivative(const std::vector<LoopTrajectory::Harmonic>& harmonics, double omega,
                             double t) {
  Vec3d sum = Vec3d::Zero();
  for (const auto& h : harmonics) {
    const double w = h.k * omega;
    sum += w * (-h.cos_coeff * std::sin(w * t) + h.sin_coeff * std::cos(w * t));
  }
  return sum;
}

}  // namespace

Vec3d LoopTrajectory::Position(double t) const {
  return centre_ + SumHarmonics(position_, 2.0 * kPi / period_, t);
}

Vec3d LoopTrajectory::Velocity(double t) const {
  return SumHarmonicsDerivative(position_, 2.0 * kPi / period_, t);
}

Vec3d LoopTrajectory::Angles(double t) const {
  Vec3d angles = base_angles_ + SumHarmonics(angles_, 2.0 * kPi / period_, t);
  angles.x() += 2.0 * kPi * turns_ * t / period_;
  return angles;
}

SE3d LoopTrajectory::WorldFromCam(double t) const {
  const Vec3d a = Angles(t);
  return SE3d(SO3d::FromMatrix(WorldFromCamRotation(a.x(), a.y(), a.z())), Position(t));
}

void LoopTrajectory::ScalePosition(double factor) {
  for (Harmonic& h : position_) {
    h.cos_coeff *= factor;
    h.sin_coeff *= factor;
  }
}

void LoopTrajectory::ScalePositionAxis(int axis, double factor) {
  for (Harmonic& h : position_) {
    h.cos_coeff[axis] *= factor;
    h.sin_coeff[axis] *= factor;
  }
}

void LoopTrajectory::ScaleAngles(double factor) {
  for (Harmonic& h : angles_) {
    h.cos_coeff *= factor;
    h.sin_coeff *= factor;
  }
}

Mat3d WorldFromCamRotation(double yaw, double pitch, double roll) {
  const Vec3d forward(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                      std::sin(pitch));
  const Vec3d right = forward.cross(Vec3d::UnitZ()).normalized();
  const Vec3d down = forward.cross(right);
  Mat3d r;
  r.col(0) = std::cos(roll) * right + std::sin(roll) * down;
  r.col(1) = -std::sin(roll) * right + std::cos(roll) * down;
  r.col(2) = forward;
  return r;
}

LoopTrajectory MakeLoopTrajectory(const Scene& scene, const TrajectoryOptions& options,
                                  double period_s, std::uint64_t seed) {
  options.Validate();
  if (!(period_s > 0.0)) throw InputError("trajectory", "the sequence must last longer than 0 s");
  const CameraRegion& region = scene.camera_region();
  Rng rng = Rng(seed).Fork(0x7ca1ec);
  // Enough samples to resolve the fastest shake component (4 Hz) many times over.
  const int samples = std::max(400, static_cast<int>(period_s * 30.0 * kSamplesPerFrame));
  double amplitude_scale = 1.0;
  for (int attempt = 0; attempt < options.max_attempts; ++attempt) {
    // After half the attempts, smaller paths: they fit more easily.
    if (attempt >= options.max_attempts / 2) amplitude_scale *= 0.97;
    LoopTrajectory trajectory = DrawTrajectory(region, options, period_s, rng, amplitude_scale);
    FitToLimits(trajectory, region, options, samples);
    if (SatisfiesScene(trajectory, scene, options, samples / kSamplesPerFrame)) return trajectory;
  }
  throw InputError("scene " + scene.name(),
                   "found no camera path with " + std::to_string(options.min_clearance_m) +
                       " m clearance and " + std::to_string(options.min_view_depth_m) +
                       " m view depth in " + std::to_string(options.max_attempts) +
                       " attempts (relax trajectory.min_clearance_m or "
                       "trajectory.min_view_depth_m)");
}

std::vector<io::TimedPose> SampleTrajectory(const LoopTrajectory& trajectory, int frames,
                                            double fps, double start_time) {
  std::vector<io::TimedPose> poses;
  poses.reserve(static_cast<std::size_t>(std::max(0, frames)));
  for (int i = 0; i < frames; ++i) {
    const double t = i / fps;
    poses.push_back({start_time + t, trajectory.WorldFromCam(t)});
  }
  return poses;
}

std::vector<io::TimedPose> MakeTrajectory(const Scene& scene, const TrajectoryOptions& options,
                                          int frames, double fps, std::uint64_t seed,
                                          double start_time) {
  if (frames < 1) throw InputError("frames", "must be at least 1");
  if (!(fps > 0.0)) throw InputError("fps", "must be positive");
  return SampleTrajectory(MakeLoopTrajectory(scene, options, frames / fps, seed), frames, fps,
                          start_time);
}

TrajectoryStats MeasureTrajectory(const LoopTrajectory& trajectory, const Scene& scene,
                                  int samples) {
  TrajectoryStats stats;
  stats.min_clearance_m = std::numeric_limits<double>::infinity();
  stats.min_view_depth_m = std::numeric_limits<double>::infinity();
  const double dt = trajectory.period() / samples;
  Vec3d previous = trajectory.Position(0.0);
  for (int i = 0; i < samples; ++i) {
    const double t = i * dt;
    const SE3d pose = trajectory.WorldFromCam(t);
    stats.max_speed_m_s = std::max(stats.max_speed_m_s, trajectory.Velocity(t).norm());
    stats.max_angular_speed_deg_s =
        std::max(stats.max_angular_speed_deg_s, AngularSpeed(trajectory, t, 0.25 * dt) / kDeg);
    stats.min_clearance_m = std::min(stats.min_clearance_m, scene.Clearance(pose.translation()));
    const auto hit = scene.Intersect({pose.translation(), pose.rotation_matrix().col(2)});
    if (hit) stats.min_view_depth_m = std::min(stats.min_view_depth_m, hit->t);
    const Vec3d next = trajectory.Position(t + dt);
    stats.path_length_m += (next - previous).norm();
    previous = next;
  }
  return stats;
}

}  // namespace mgso::synth
