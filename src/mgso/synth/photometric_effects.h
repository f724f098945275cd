#pragma once
// The camera between scene radiance and pixel values, with optional photometric effects that
// real cameras add and that DSO's photometric calibration models (Engel et al., "A
// Photometrically Calibrated Benchmark for Monocular Visual Odometry", 2016):
//
//   I(x) = clip(f(e / e_max · V(x) · L(x)) + n(x))
//
// with L the rendered radiance (1 = full scale), e the exposure time of the frame, V the
// vignette, f the camera response and n sensor noise. All default off: the clean camera is
// I = round(255 · clip(L)).
//
// DSO undoes exactly this model: its inverse response G (pcalib.txt) gives
// G(I) = 255 · e / e_max · V · L, and dividing by the vignette (vignette.png) and exposure
// time (times.txt) recovers the radiance up to one global scale.

#include <cstdint>
#include <vector>

#include "mgso/image/image.h"

namespace mgso::synth {

struct PhotometricOptions {
  // Exposure time: constant exposure_ms, or with exposure_changes a smooth periodic variation
  // between exposure_ms · 2^-exposure_range_stops and exposure_ms.
  bool exposure_changes = false;
  double exposure_ms = 10.0;
  double exposure_range_stops = 1.5;
  // Radial falloff reaching vignette_corner at the image corners.
  bool vignette = false;
  double vignette_corner = 0.55;
  // An sRGB-like nonlinear response (else linear).
  bool response = false;
  double noise_sigma = 0.0;  // Gaussian noise, in 8-bit levels
  // Motion blur: each frame averages motion_blur_samples renders spread over its exposure
  // time (centred on the frame's timestamp, where the ground truth pose is).
  bool motion_blur = false;
  int motion_blur_samples = 5;

  template <typename V>
  void VisitFields(V&& v) {
    v("exposure_changes", exposure_changes);
    v("exposure_ms", exposure_ms);
    v("exposure_range_stops", exposure_range_stops);
    v("vignette", vignette);
    v("vignette_corner", vignette_corner);
    v("response", response);
    v("noise_sigma", noise_sigma);
    v("motion_blur", motion_blur);
    v("motion_blur_samples", motion_blur_samples);
  }
  void Validate() const;
};

class PhotometricCamera {
 public:
  // width × height images, principal point (cx, cy); `period_s` is the sequence's loop
  // period (the exposure variation loops with it when it is longer than a few seconds).
  PhotometricCamera(const PhotometricOptions& options, int width, int height, double cx, double cy,
                    double period_s, std::uint64_t seed);

  const PhotometricOptions& options() const { return options_; }

  // Exposure time of the frame at time t (seconds since the start).
  double ExposureMs(double t) const;

  // Pixel values of a frame: radiance → exposure, vignette, response, noise, 8 bits.
  // frame_index seeds the noise.
  ImageRgb8 Expose(const ImageRgbF& radiance, double exposure_ms, int frame_index) const;

  // V(x) in (0, 1], 1 at the principal point (all ones without vignetting).
  const ImageF& vignette() const { return vignette_; }
  // The vignette as DSO's 16-bit vignette.png: round(65535 · V).
  ImageU16 VignetteImage() const;
  // f(x) for x in [0, 1] (identity without a response), in [0, 1].
  double Response(double x) const;
  // DSO's pcalib.txt values: G[v] = 255 · f⁻¹(v / 255) for v = 0..255, strictly increasing.
  std::vector<double> InverseResponse() const;

 private:
  PhotometricOptions options_;
  ImageF vignette_;
  // The exposure variation Σ a_k sin(2π f_k t + φ_k), before normalization to [-1, 1].
  double ExposureSignal(double t) const;

  std::uint64_t seed_;
  std::vector<double> exposure_hz_;
  std::vector<double> exposure_amplitude_;
  std::vector<double> exposure_phase_;
  double exposure_norm_ = 1.0;
};

}  // namespace mgso::synth
