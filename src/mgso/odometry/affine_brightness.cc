#include "mgso/odometry/affine_brightness.h"

#include "mgso/util/error.h"

namespace mgso::odometry {

PhotometricMode ParsePhotometricMode(const std::string& text, const std::string& source) {
  if (text == "calibrated") return PhotometricMode::kCalibrated;
  if (text == "free") return PhotometricMode::kFree;
  if (text == "fixed") return PhotometricMode::kFixed;
  throw InputError(source,
                   "unknown photometric mode '" + text + "' (expected calibrated, free or fixed)");
}

const char* PhotometricModeName(PhotometricMode mode) {
  switch (mode) {
    case PhotometricMode::kCalibrated:
      return "calibrated";
    case PhotometricMode::kFree:
      return "free";
    case PhotometricMode::kFixed:
      return "fixed";
  }
  return "?";
}

AffinePrior AffinePriorFor(PhotometricMode mode) {
  switch (mode) {
    case PhotometricMode::kCalibrated:
      return {1e12, 1e8, false, false};
    case PhotometricMode::kFree:
      return {0.0, 0.0, false, false};
    case PhotometricMode::kFixed:
      return {1e14, 1e14, true, true};
  }
  return {};
}

}  // namespace mgso::odometry
