#pragma once
// DSO's photometric calibration: the inverse camera response G (raw intensity → irradiance,
// up to scale) and the vignette V (relative attenuation per pixel). The corrected image is
// I(x) = G(raw(x)) / V(x), on the raw (distorted) image, before undistortion.

#include <string>
#include <vector>

#include "mgso/image/image.h"

namespace mgso {

class PhotometricCalibration {
 public:
  // The identity: G(v) = v, V = 1.
  PhotometricCalibration();

  // Reads the inverse response from response_path (pcalib.txt: one line of at least 256
  // strictly increasing values) and the vignette from vignette_path (an 8- or 16-bit
  // grayscale image); an empty path leaves that part the identity. When width and height
  // are positive the vignette must have that size (the camera's input size). Throws
  // InputError naming the file (and line) for an unreadable or malformed file.
  static PhotometricCalibration Load(const std::string& response_path,
                                     const std::string& vignette_path, int width = 0,
                                     int height = 0);

  // From values: G's table (normalized as Load does; at least 256 strictly increasing values;
  // empty: identity) and V (normalized to max 1; empty: none). Throws InputError(source, ...)
  // for invalid values.
  static PhotometricCalibration FromValues(std::vector<float> inverse_response, ImageF vignette,
                                           const std::string& source = "photometric calibration");

  // G[raw] / V per pixel. Pixels where V = 0 (no light reaches them) are 0. The image must
  // have the vignette's size (InputError otherwise).
  ImageF Correct(const ImageU8& raw) const;
  ImageRgbF CorrectRgb(const ImageRgb8& raw) const;

  bool has_response() const { return has_response_; }
  bool has_vignette() const { return !vignette_.empty(); }
  // G, normalized so that G[0] = 0 and its last entry (G[255] for 256 entries) is 255, as
  // DSO normalizes it. Always at least 256 entries (the identity when !has_response()).
  const std::vector<float>& inverse_response() const { return inverse_response_; }
  // V normalized to a maximum of 1; empty when !has_vignette().
  const ImageF& vignette() const { return vignette_; }

 private:
  void SetResponse(std::vector<float> values, const std::string& source, int line);
  void SetVignette(ImageF vignette, const std::string& source);
  template <int C>
  Image<float, C> CorrectImpl(const Image<std::uint8_t, C>& raw) const;

  std::vector<float> inverse_response_;
  bool has_response_ = false;
  ImageF vignette_;
  ImageF inverse_vignette_;  // 1 / V, 0 where V = 0.
  std::string vignette_source_;
};

}  // namespace mgso
