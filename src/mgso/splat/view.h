#pragma once
// A camera view to render: pinhole intrinsics with DSO's pixel convention (pixel centres at
// integer coordinates, the full cx, cy) and the world→camera transform (OpenCV axes: x
// right, y down, z forward).

#include "mgso/camera/pinhole_camera.h"
#include "mgso/geometry/se3.h"

namespace mgso::splat {

// How a camera's image relates to the map's colours: image = gain · render + offset, the
// same for the three channels (an exposure time and an affine brightness, e.g. DSO's
// t·e^a and b). The map holds the colours of one reference exposure; the identity leaves a
// render as it is.
struct ColourAffine {
  float gain = 1.0f;
  float offset = 0.0f;
  bool identity() const { return gain == 1.0f && offset == 0.0f; }
  float Apply(float colour) const { return gain * colour + offset; }
  float Invert(float image) const { return (image - offset) / gain; }
};

struct View {
  PinholeCamera camera;
  SE3d cam_from_world;
};

}  // namespace mgso::splat
