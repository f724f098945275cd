#pragma once
// The undistorted pinhole camera everything downstream of the Undistorter works with, and
// the intrinsics of its image pyramid.

#include <string>

#include <Eigen/Core>

// NumPyramidLevels(width, height, max_levels = 6, min_pixels = 5000), DSO's level count,
// lives with the pyramids; it comes with this header because every pyramid of this camera
// uses it together with AtPyramidLevel.
#include "mgso/image/pyramid.h"

namespace mgso {

struct PinholeCamera {
  int width = 0;
  int height = 0;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;

  Eigen::Matrix3d K() const;
  Eigen::Matrix3d KInverse() const;

  // Pixel of p_cam (no check of z or of the image bounds).
  Eigen::Vector2d Project(const Eigen::Vector3d& p_cam) const {
    return {fx * p_cam.x() / p_cam.z() + cx, fy * p_cam.y() / p_cam.z() + cy};
  }
  // The point at depth z = depth on the ray through pixel (depth 1: the normalized ray).
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel, double depth = 1.0) const {
    return {depth * (pixel.x() - cx) / fx, depth * (pixel.y() - cy) / fy, depth};
  }

  // True if pixel lies in [border, width − 1 − border] × [border, height − 1 − border].
  bool InImage(const Eigen::Vector2d& pixel, double border = 0.0) const {
    return pixel.x() >= border && pixel.y() >= border && pixel.x() <= width - 1.0 - border &&
           pixel.y() <= height - 1.0 - border;
  }

  // The camera of pyramid level `level` (0 = this one) of a 2×2-mean pyramid (DSO's rule):
  // size >> level, f_l = f / 2^l, c_l = (c + 0.5) / 2^l − 0.5. The −0.5/+0.5 keep pixel
  // centres at integer coordinates: level-0 pixels 0 and 1 average into level-1 pixel 0,
  // whose centre is level-0 coordinate 0.5.
  PinholeCamera AtPyramidLevel(int level) const;
  // The camera of the image resampled by `factor` (size rounded to the nearest integer,
  // intrinsics scaled exactly: f' = f s, c' = (c + 0.5) s − 0.5).
  PinholeCamera Scaled(double factor) const;
  // The camera of the image resampled to new_width × new_height (per-axis factors).
  PinholeCamera Resized(int new_width, int new_height) const;

  // Throws InputError(source, ...) unless width, height, fx and fy are positive and all
  // values finite.
  void Validate(const std::string& source = "pinhole camera") const;

  bool operator==(const PinholeCamera&) const = default;
};

}  // namespace mgso
