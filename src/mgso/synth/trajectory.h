#pragma once
// Smooth, hand-held-like camera paths that loop: position and viewing angles are sums of
// harmonics of the sequence's own period, so the pose at the end of the sequence returns
// exactly to the pose at its start (the frame after the last would equal the first), and
// every derivative is continuous around the loop.
//
// A path is a few low-frequency components (a walk around the middle of the room, looking
// around with a base direction swinging by tens of degrees, a little pitch and roll) plus a
// gentle "hand shake" of higher harmonics (1-4 Hz, millimetres and tenths of a degree). It is
// drawn from the seed, then scaled to respect the speed limits, and rejected and redrawn if
// the camera would come closer than the clearance to any surface or look at one from too
// close.

#include <cstdint>
#include <vector>

#include "mgso/geometry/se3.h"
#include "mgso/io/dataset.h"
#include "mgso/synth/scene.h"

namespace mgso::synth {

struct TrajectoryOptions {
  double max_speed_m_s = 0.6;             // hard limit on the camera centre's speed
  double max_angular_speed_deg_s = 40.0;  // hard limit on the rotation rate
  double min_clearance_m = 0.5;           // from the camera centre to every surface
  double min_view_depth_m = 1.0;          // the optical axis must hit nothing closer
  double shake_m = 0.002;                 // rms hand-shake translation (per axis)
  double shake_deg = 0.15;                // rms hand-shake rotation (per angle)
  // Duration of one lap of the main motion; longer sequences make several laps (with a
  // slow drift, so laps differ), shorter ones one.
  double lap_s = 12.0;
  int max_attempts = 200;  // random paths drawn before giving up

  template <typename V>
  void VisitFields(V&& v) {
    v("max_speed_m_s", max_speed_m_s);
    v("max_angular_speed_deg_s", max_angular_speed_deg_s);
    v("min_clearance_m", min_clearance_m);
    v("min_view_depth_m", min_view_depth_m);
    v("shake_m", shake_m);
    v("shake_deg", shake_deg);
    v("lap_s", lap_s);
    v("max_attempts", max_attempts);
  }
  void Validate() const;
};

// A periodic trajectory, evaluable at any time.
class LoopTrajectory {
 public:
  struct Harmonic {
    int k = 1;                        // multiple of the base frequency 1 / period
    Vec3d cos_coeff = Vec3d::Zero();  // value = Σ c cos(kωt) + s sin(kωt)
    Vec3d sin_coeff = Vec3d::Zero();
  };

  LoopTrajectory() = default;
  LoopTrajectory(double period_s, const Vec3d& centre, std::vector<Harmonic> position,
                 const Vec3d& base_angles, double turns, std::vector<Harmonic> angles);

  double period() const { return period_; }
  Vec3d Position(double t) const;
  Vec3d Velocity(double t) const;
  // (yaw, pitch, roll) in radians: yaw about world +z from +x, pitch up from the horizontal,
  // roll about the optical axis.
  Vec3d Angles(double t) const;
  SE3d WorldFromCam(double t) const;

  // Uniform scaling of the motion about its centre (used to meet the limits).
  void ScalePosition(double factor);
  void ScalePositionAxis(int axis, double factor);
  void ScaleAngles(double factor);
  void set_turns(double turns) { turns_ = turns; }
  double turns() const { return turns_; }

 private:
  double period_ = 1.0;
  Vec3d centre_ = Vec3d::Zero();
  std::vector<Harmonic> position_;
  Vec3d base_angles_ = Vec3d::Zero();
  double turns_ = 0.0;  // full turns of yaw per period
  std::vector<Harmonic> angles_;
};

// The camera orientation (OpenCV axes) of a viewing direction given by yaw, pitch and roll.
Mat3d WorldFromCamRotation(double yaw, double pitch, double roll);

// Draws a loop of the given period through the scene's camera region. Throws InputError when
// no draw satisfies the clearance and view constraints within options.max_attempts.
LoopTrajectory MakeLoopTrajectory(const Scene& scene, const TrajectoryOptions& options,
                                  double period_s, std::uint64_t seed);

// Poses at t_i = i / fps for i in [0, frames), stamped start_time + t_i. The loop period is
// frames / fps.
std::vector<io::TimedPose> SampleTrajectory(const LoopTrajectory& trajectory, int frames,
                                            double fps, double start_time);

// MakeLoopTrajectory with period frames / fps, sampled at the frames.
std::vector<io::TimedPose> MakeTrajectory(const Scene& scene, const TrajectoryOptions& options,
                                          int frames, double fps, std::uint64_t seed,
                                          double start_time = 0.0);

// Properties of a trajectory, measured on a fine time grid (for checks and reports).
struct TrajectoryStats {
  double max_speed_m_s = 0.0;
  double max_angular_speed_deg_s = 0.0;
  double path_length_m = 0.0;
  double min_clearance_m = 0.0;
  double min_view_depth_m = 0.0;  // optical-axis hit distance, minimum over the samples
};
TrajectoryStats MeasureTrajectory(const LoopTrajectory& trajectory, const Scene& scene,
                                  int samples);

}  // namespace mgso::synth
