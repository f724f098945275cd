#include "mgso/odometry/back_end/window.h"

#include "mgso/image/bilinear.h"

namespace mgso::odometry {

bool MakeActivePoint(const FramePyramid& host, float u, float v, float idepth, int type,
                     ActivePoint* point) {
  const ImageGradF& image = host.images[0];
  const int border = kPatternPadding + 2;
  if (!(u >= border && v >= border && u < image.width() - border - 1 &&
        v < image.height() - border - 1)) {
    return false;
  }
  point->u = u;
  point->v = v;
  point->idepth = idepth;
  point->type = type;
  for (int j = 0; j < kPatternSize; ++j) {
    float sample[3];
    SampleBilinear(image, u + static_cast<float>(kResidualPattern[j][0]),
                   v + static_cast<float>(kResidualPattern[j][1]), sample);
    point->color[j] = sample[0];
    point->weight[j] = GradientWeight(sample[1] * sample[1] + sample[2] * sample[2]);
  }
  return true;
}

}  // namespace mgso::odometry
