#pragma once
// DSO's affine brightness model. Each frame i has (a_i, b_i) mapping "global" irradiance to
// its intensities: I_i = t_i·e^{a_i}·B + b_i (t_i the exposure time). A point seen in host h
// with intensity I_h is predicted in target t as a_ht·I_h + b_ht with (fromToVecExposure)
//   a_ht = e^{a_t − a_h} · t_t / t_h,   b_ht = b_t − a_ht · b_h.

#include <cmath>
#include <string>

#include "mgso/geometry/types.h"

namespace mgso::odometry {

struct AffineBrightness {
  double a = 0.0;
  double b = 0.0;
};

// (a_ht, b_ht) from host to target; exposures in any common unit (1 when unknown).
inline Vec2d RelativeBrightness(double exposure_host, double exposure_target,
                                const AffineBrightness& host, const AffineBrightness& target) {
  const double a = std::exp(target.a - host.a) * exposure_target / exposure_host;
  return {a, target.b - a * host.b};
}

// How (a, b) are treated (DSO's `mode=`):
//  - kCalibrated (mode 0): photometric calibration and exposure times explain brightness;
//    a and b get strong priors (1e12, 1e8), effectively fixed.
//  - kFree (mode 1): no calibration; a and b are estimated freely (no prior).
//  - kFixed (mode 2): a and b are held at 0.
enum class PhotometricMode { kCalibrated, kFree, kFixed };

// "calibrated", "free", "fixed"; InputError(source) otherwise.
PhotometricMode ParsePhotometricMode(const std::string& text, const std::string& source);
const char* PhotometricModeName(PhotometricMode mode);

// Hessian weights of the priors pulling a and b towards 0 (DSO's setting_affineOptModeA/B
// and, for fixed parameters, setting_initialAffAPrior/BPrior).
struct AffinePrior {
  double a = 0.0;
  double b = 0.0;
  bool fix_a = false;  // excluded from optimization altogether (coarse tracker)
  bool fix_b = false;
};
AffinePrior AffinePriorFor(PhotometricMode mode);

}  // namespace mgso::odometry
