#pragma once
// Image-quality metrics of rendered views against the input frames, as the 3DGS evaluation
// (metrics.py) computes them on saved 8-bit images, intensities scaled to [0, 1]:
//
//   PSNR = 10·log10(1 / MSE), MSE over every pixel and channel          (dB)
//   SSIM = mean of the SSIM map, 11×11 Gaussian window σ = 1.5, C1 = 0.01², C2 = 0.03²,
//          per channel, zero padding ("same" output), as 3DGS's loss_utils.ssim
//          (splat/image_loss.h has the formula and the border convention)
//
// SSIM is computed here in double precision (separable window), not with the training
// loss's float maps (splat::Ssim): σ² = E[x²] − μ² cancels in float, which moves the mean
// SSIM by up to ~1e-5 on noisy images; the two agree to ~1e-5.
//
// Both images must have the same size; the sources name them in the error otherwise.

#include <string>

#include "mgso/image/image.h"

namespace mgso::eval {

// Throws InputError("<a_source> vs <b_source>", "...") unless a and b have the same size and
// are not empty.
void RequireSameSize(const ImageRgb8& a, const ImageRgb8& b, const std::string& a_source,
                     const std::string& b_source);

// Exact for 8-bit images: MSE = Σ d² / (255²·n) with Σ d² summed in integers. Identical
// images give splat::kMaxPsnr (100 dB) rather than +∞, as splat::Psnr, so that means stay
// finite.
double Psnr(const ImageRgb8& a, const ImageRgb8& b, const std::string& a_source = "image a",
            const std::string& b_source = "image b");

// Mean SSIM of the two images scaled to [0, 1], in double precision.
double Ssim(const ImageRgb8& a, const ImageRgb8& b, const std::string& a_source = "image a",
            const std::string& b_source = "image b");

// Per pixel: the mean over the channels of |a − b| / 255, in [0, 1]. [H·W]
ImageF AbsoluteErrorMap(const ImageRgb8& a, const ImageRgb8& b);

}  // namespace mgso::eval
