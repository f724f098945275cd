#include "mgso/camera/pinhole_camera.h"

#include <cmath>
#include <sstream>

#include "mgso/util/error.h"

namespace mgso {

Eigen::Matrix3d PinholeCamera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
  return k;
}

Eigen::Matrix3d PinholeCamera::KInverse() const {
  Eigen::Matrix3d k_inverse;
  k_inverse << 1.0 / fx, 0.0, -cx / fx, 0.0, 1.0 / fy, -cy / fy, 0.0, 0.0, 1.0;
  return k_inverse;
}

PinholeCamera PinholeCamera::AtPyramidLevel(int level) const {
  MGSO_CHECK(level >= 0 && level < 31, "bad pyramid level " << level);
  const double scale = 1.0 / static_cast<double>(1 << level);
  PinholeCamera camera;
  camera.width = width >> level;
  camera.height = height >> level;
  camera.fx = fx * scale;
  camera.fy = fy * scale;
  camera.cx = (cx + 0.5) * scale - 0.5;
  camera.cy = (cy + 0.5) * scale - 0.5;
  return camera;
}

PinholeCamera PinholeCamera::Scaled(double factor) const {
  MGSO_CHECK(factor > 0.0 && std::isfinite(factor), "bad scale factor " << factor);
  PinholeCamera camera;
  camera.width = static_cast<int>(std::lround(width * factor));
  camera.height = static_cast<int>(std::lround(height * factor));
  camera.fx = fx * factor;
  camera.fy = fy * factor;
  camera.cx = (cx + 0.5) * factor - 0.5;
  camera.cy = (cy + 0.5) * factor - 0.5;
  return camera;
}

PinholeCamera PinholeCamera::Resized(int new_width, int new_height) const {
  MGSO_CHECK(new_width > 0 && new_height > 0 && width > 0 && height > 0,
             "bad resize " << width << "x" << height << " -> " << new_width << "x" << new_height);
  const double sx = static_cast<double>(new_width) / width;
  const double sy = static_cast<double>(new_height) / height;
  PinholeCamera camera;
  camera.width = new_width;
  camera.height = new_height;
  camera.fx = fx * sx;
  camera.fy = fy * sy;
  camera.cx = (cx + 0.5) * sx - 0.5;
  camera.cy = (cy + 0.5) * sy - 0.5;
  return camera;
}

void PinholeCamera::Validate(const std::string& source) const {
  std::ostringstream problem;
  if (width <= 0 || height <= 0) {
    problem << "image size " << width << "x" << height << " must be positive";
  } else if (!(std::isfinite(fx) && std::isfinite(fy) && std::isfinite(cx) && std::isfinite(cy))) {
    problem << "intrinsics must be finite (fx=" << fx << " fy=" << fy << " cx=" << cx
            << " cy=" << cy << ")";
  } else if (!(fx > 0.0 && fy > 0.0)) {
    problem << "focal lengths must be positive (fx=" << fx << " fy=" << fy << ")";
  }
  if (!problem.str().empty()) throw InputError(source, problem.str());
}

}  // namespace mgso
