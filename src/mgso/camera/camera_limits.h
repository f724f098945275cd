#pragma once
// Limits on what a calibration may say, so that a typo (fx = 1e300, a 10^6 × 10^6 image) is
// an error naming the file rather than a run that tracks nothing or an allocation failure
// deep inside. Every reader of intrinsics and image sizes checks them.

#include <optional>
#include <string>

namespace mgso {

// Sides above 65536 pixels, or more than 2^28 pixels (16384 × 16384), are no camera's.
inline constexpr int kMaxImageSide = 65536;
inline constexpr long long kMaxImagePixels = 1LL << 28;
// About what the system holds per pixel of one frame: the float pyramids and gradients of the
// odometry, the undistortion map and the renderer's buffers (a conservative bound for the
// physical memory check).
inline constexpr long long kBytesPerImagePixel = 256;
// Focal lengths outside [0.01, 100] × the image side are a 0.6° to 179° field of view: a typo.
inline constexpr double kMinFocalFactor = 0.01;
inline constexpr double kMaxFocalFactor = 100.0;

// Why a width × height image cannot be processed here (a side out of [1, kMaxImageSide],
// too many pixels, or more than the machine's physical memory), or nullopt.
std::optional<std::string> ImageSizeProblem(long long width, long long height);
// Why fx, fy (pixels) are no focal lengths of a width × height image: not finite, or outside
// [kMinFocalFactor, kMaxFocalFactor] × width (fx) or × height (fy); or nullopt.
std::optional<std::string> FocalLengthProblem(double fx, double fy, int width, int height);

}  // namespace mgso
