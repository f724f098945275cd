#include "mgso/odometry/front_end/frame.h"

#include <algorithm>

#include "mgso/image/gradient.h"
#include "mgso/image/pyramid.h"
#include "mgso/util/error.h"

namespace mgso::odometry {

FramePyramid BuildFramePyramid(const ImageF& intensity, const PinholeCamera& camera, int num_levels,
                               const std::vector<float>* gradient_weight) {
  MGSO_CHECK(intensity.SameSize(camera.width, camera.height),
             "intensity image " << intensity.width() << "x" << intensity.height()
                                << " does not match the camera " << camera.width << "x"
                                << camera.height);
  if (num_levels <= 0) num_levels = NumPyramidLevels(camera.width, camera.height);
  FramePyramid pyramid;
  const std::vector<ImageF> levels = BuildMeanPyramid(intensity, num_levels);
  pyramid.images.reserve(num_levels);
  pyramid.squared_gradients.reserve(num_levels);
  pyramid.cameras.reserve(num_levels);
  for (int l = 0; l < num_levels; ++l) {
    pyramid.images.push_back(ComputeGradients(levels[l]));
    ImageF squared = SquaredGradientMagnitude(pyramid.images.back());
    if (gradient_weight != nullptr && gradient_weight->size() >= 256) {
      const float* image = levels[l].data();
      float* out = squared.data();
      for (std::size_t i = 0; i < squared.num_pixels(); ++i) {
        const int index = std::clamp(static_cast<int>(image[i] + 0.5f), 0, 255);
        const float w = (*gradient_weight)[index];
        out[i] *= w * w;
      }
    }
    pyramid.squared_gradients.push_back(std::move(squared));
    pyramid.cameras.push_back(camera.AtPyramidLevel(l));
  }
  return pyramid;
}

}  // namespace mgso::odometry
