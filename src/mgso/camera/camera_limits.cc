#include "mgso/camera/camera_limits.h"

#include <cmath>
#include <sstream>

#include "mgso/util/file_read.h"

namespace mgso {

std::optional<std::string> ImageSizeProblem(long long width, long long height) {
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide) {
    return "image size " + size + ": each side must be in [1, " + std::to_string(kMaxImageSide) +
           "] pixels";
  }
  const long long pixels = width * height;
  if (pixels > kMaxImagePixels) {
    return "image size " + size + " has more than " + std::to_string(kMaxImagePixels) + " pixels";
  }
  const std::uintmax_t memory = PhysicalMemoryBytes();
  if (memory > 0 && static_cast<std::uintmax_t>(pixels * kBytesPerImagePixel) > memory) {
    return "image size " + size + " needs about " +
           std::to_string((pixels * kBytesPerImagePixel) >> 20) + " MiB, more than the " +
           std::to_string(memory >> 20) + " MiB of this machine's memory";
  }
  return std::nullopt;
}

std::optional<std::string> FocalLengthProblem(double fx, double fy, int width, int height) {
  const auto bad = [](double f, int side) {
    return !std::isfinite(f) || f < kMinFocalFactor * side || f > kMaxFocalFactor * side;
  };
  if (!bad(fx, width) && !bad(fy, height)) return std::nullopt;
  std::ostringstream problem;
  problem << "focal lengths fx=" << fx << " fy=" << fy << " are not those of a " << width << "x"
          << height << " image (expected " << kMinFocalFactor << " to " << kMaxFocalFactor
          << " times the width for fx and the height for fy)";
  return problem.str();
}

}  // namespace mgso
