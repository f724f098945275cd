#pragma once
// Intensity gradients as DSO's makeImages computes them: central differences
// dI/dx = (I(x+1) − I(x−1)) / 2, dI/dy likewise; pixels on the image border get zero
// gradient (they are never selected or sampled there).

#include "mgso/image/image.h"

namespace mgso {

// Per pixel (I, dI/dx, dI/dy).
ImageGradF ComputeGradients(const ImageF& image);
// |∇I|² per pixel from the output of ComputeGradients.
ImageF SquaredGradientMagnitude(const ImageGradF& gradients);

}  // namespace mgso
