#pragma once
// Image pyramids.
//
// Both pyramids put the centre of level-(l+1) pixel x at level-l coordinate 2x + 0.5 (the
// centre of the 2×2 block it summarises), so one intrinsics rule serves both:
// f_{l+1} = f_l / 2, c_{l+1} = (c_l + 0.5) / 2 − 0.5 (PinholeCamera::AtPyramidLevel).
//
// - The photometric pyramid is DSO's: the plain 2×2 mean (reference/dso.md, "Pyramid").
// - The Gaussian pyramid for 3DGS training (Photo-SLAM's coarse-to-fine scheme) smooths
//   before subsampling with the separable binomial [1 3 3 1]/8, whose even length keeps
//   the same half-pixel centre.
// Odd sizes drop the last row/column (size_{l+1} = size_l / 2).

#include <vector>

#include "mgso/image/image.h"

namespace mgso {

// DSO's level count: keep halving while width and height are even, width·height > min_pixels
// and fewer than max_levels levels exist. 640×480 gives 4 levels (coarsest 80×60).
int NumPyramidLevels(int width, int height, int max_levels = 6, int min_pixels = 5000);

ImageF Downsample2x2Mean(const ImageF& image);
// levels[0] is `image` itself; num_levels >= 1.
std::vector<ImageF> BuildMeanPyramid(const ImageF& image, int num_levels);

template <int C>
Image<float, C> DownsampleGaussian(const Image<float, C>& image);
template <int C>
std::vector<Image<float, C>> BuildGaussianPyramid(const Image<float, C>& image, int num_levels);

extern template ImageF DownsampleGaussian<1>(const ImageF&);
extern template ImageRgbF DownsampleGaussian<3>(const ImageRgbF&);
extern template std::vector<ImageF> BuildGaussianPyramid<1>(const ImageF&, int);
extern template std::vector<ImageRgbF> BuildGaussianPyramid<3>(const ImageRgbF&, int);

}  // namespace mgso
