#pragma once
// A camera view to render: pinhole intrinsics with DSO's pixel convention (pixel centres at
// integer coordinates, the full cx, cy) and the world→camera transform (OpenCV axes: x
// right, y down, z forward).

#include "mgso/camera/pinhole_camera.h"
#include "mgso/geometry/se3.h"

namespace mgso::splat {

struct View {
  PinholeCamera camera;
  SE3d cam_from_world;
};

}  // namespace mgso::splat
