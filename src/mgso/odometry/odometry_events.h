#pragma once
// What the odometry tells the rest of the system (the mapper, the trajectory writer), as
// value types: nothing here refers to the odometry's internal state. Images are shared
// immutable data.
//
// Conventions: poses are world_from_cam in the current segment's world (the first
// keyframe of the segment is its origin; its scale is arbitrary, mean inverse depth 1 at
// initialization). A tracking loss starts a new segment with its own world and scale.

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <variant>
#include <vector>

#include "mgso/geometry/se3.h"
#include "mgso/image/image.h"

namespace mgso::odometry {

// A point of a keyframe: host pixel, inverse depth, colour (RGB in [0, 1]) and how it was
// made. Active and marginalized points are the odometry's own (they constrain the poses);
// extra and interpolated points are MGSO's densification (module densify), which never
// enters the pose estimation.
struct KeyframePoint {
  enum class Source : std::uint8_t {
    kActive = 0,        // in the window optimization now
    kMarginalized = 1,  // was active, moved into the marginalization prior
    kExtra = 2,         // traced and fitted against the window, not used for poses
    kInterpolated = 3,  // Delaunay interpolation in a flat region
  };
  float u = 0.0f;
  float v = 0.0f;
  float idepth = 0.0f;
  // H_ρρ of the inverse depth (a precision) for measured points; 0 for interpolated ones.
  float idepth_hessian = 0.0f;
  // Measured points: idepth_hessian. Interpolated points: the triangle's confidence in
  // [0, 1] (densify::InterpolatedPoint).
  float confidence = 0.0f;
  std::array<float, 3> rgb{};
  Source source = Source::kActive;
};
const char* KeyframePointSourceName(KeyframePoint::Source source);
// The colour of the pixel nearest to (u, v), clamped to the image, RGB in [0, 1].
std::array<float, 3> PointColour(const ImageRgb8& rgb, float u, float v);

// A frame's brightness in DSO's model I = t·e^a·B + b (affine_brightness.h): exposure time t
// (1 when unknown: `timed` false), affine (a, b) with b in 8-bit intensity levels. `known`
// is false where the odometry has not estimated it (frames before initialization, lost).
struct FrameBrightness {
  bool known = false;
  bool timed = false;
  double exposure = 1.0;
  double a = 0.0;
  double b = 0.0;
  double Gain() const { return exposure * std::exp(a); }  // t·e^a
};

// Every input frame, when it has been tracked (or found lost).
struct FramePoseEvent {
  int frame_id = 0;
  double timestamp = 0.0;
  int segment = 0;
  bool tracked = false;  // false: lost (no pose) or still initializing
  bool is_keyframe = false;
  SE3d world_from_cam;  // at tracking time; refined later through keyframe updates
  double tracking_rmse = 0.0;
  FrameBrightness brightness;  // at tracking time
};

// A new keyframe, after its first window optimization.
struct KeyframeEvent {
  int keyframe_id = 0;
  int frame_id = 0;
  double timestamp = 0.0;
  int segment = 0;
  SE3d world_from_cam;
  std::shared_ptr<const ImageRgb8> rgb;  // undistorted colour image
  std::vector<KeyframePoint> points;     // the points it hosts
  FrameBrightness brightness;
};

// After each window optimization: the current poses of the window's keyframes and their
// hosted points (active ones first, then those already marginalized).
struct WindowUpdateEvent {
  int segment = 0;
  struct Entry {
    int keyframe_id = 0;
    SE3d world_from_cam;
    std::vector<KeyframePoint> points;
    FrameBrightness brightness;
  };
  std::vector<Entry> keyframes;
};

// A keyframe leaves the window (marginalized): its final pose and points.
struct KeyframeFinalEvent {
  int keyframe_id = 0;
  int segment = 0;
  SE3d world_from_cam;
  std::vector<KeyframePoint> points;
  int frame_id = -1;  // the input frame it was made from
  FrameBrightness brightness;
};

// Tracking was lost (or initialization failed) and a new segment begins.
struct SegmentStartEvent {
  int segment = 0;
  int first_frame_id = 0;
};

using OdometryEvent = std::variant<FramePoseEvent, KeyframeEvent, WindowUpdateEvent,
                                   KeyframeFinalEvent, SegmentStartEvent>;

}  // namespace mgso::odometry
