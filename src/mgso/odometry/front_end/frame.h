#pragma once
// A frame as the odometry sees it: undistorted, photometrically corrected intensities in an
// image pyramid with gradients (DSO's FrameHessian::makeImages), plus the undistorted colour
// image kept for the mapper.

#include <optional>
#include <vector>

#include "mgso/camera/pinhole_camera.h"
#include "mgso/geometry/se3.h"
#include "mgso/image/image.h"

namespace mgso::odometry {

struct FramePyramid {
  // Per level: (I, dI/dx, dI/dy) with I in [0, 255] (irradiance units when calibrated).
  std::vector<ImageGradF> images;
  // Per level: |∇I|², weighted by the squared response derivative when a response is known.
  std::vector<ImageF> squared_gradients;
  // Per level: the pinhole camera of that level (PinholeCamera::AtPyramidLevel).
  std::vector<PinholeCamera> cameras;

  int num_levels() const { return static_cast<int>(images.size()); }
  int width(int level = 0) const { return images[level].width(); }
  int height(int level = 0) const { return images[level].height(); }
};

// Builds the mean pyramid (DSO's level count unless num_levels > 0), gradients and squared
// gradient magnitudes. `gradient_weight`, when given, maps an intensity to the weight of its
// squared gradient (DSO multiplies by B'(I)², the derivative of the response, so that
// selection compares gradients in raw-intensity units); 256 entries over [0, 255].
FramePyramid BuildFramePyramid(const ImageF& intensity, const PinholeCamera& camera,
                               int num_levels = 0,
                               const std::vector<float>* gradient_weight = nullptr);

// What the odometry consumes per input frame.
struct PreparedFrame {
  int id = 0;              // input frame index
  double timestamp = 0.0;  // seconds
  double exposure = 1.0;   // exposure time (ms) when known, else 1
  bool has_exposure = false;
  ImageRgb8 rgb;                       // undistorted colour (for the mapper)
  FramePyramid pyramid;                // undistorted, corrected intensity pyramid
  std::optional<SE3d> world_from_cam;  // ground truth, for evaluation only
};

}  // namespace mgso::odometry
