#include "mgso/camera/photometric_calibration.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>
#include <string_view>

#include "mgso/image/image_io.h"
#include "mgso/util/error.h"
#include "mgso/util/file_read.h"

namespace mgso {
namespace {

constexpr int kNumRawValues = 256;  // 8-bit images.

std::vector<float> ReadResponseFile(const std::string& path) {
  std::istringstream file(ReadFileChecked(path, kMaxSettingsFileBytes));
  std::string line;
  if (!std::getline(file, line)) {
    throw InputError(path, 1, "empty file; expected one line of at least 256 increasing values");
  }
  std::istringstream stream(line);
  std::vector<float> values;
  std::string token;
  while (stream >> token) {
    std::string_view text = token;
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    float value = 0.0f;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    const bool ok =
        error == std::errc() && end == text.data() + text.size() && std::isfinite(value);
    if (!ok) {
      throw InputError(path, 1,
                       "'" + token + "' (value " + std::to_string(values.size() + 1) +
                           ") is not a finite number");
    }
    values.push_back(value);
  }
  return values;
}

// 8- or 16-bit grayscale (8-bit values are widened; the scale cancels in the normalization).
ImageF ReadVignetteImage(const std::string& path) {
  const ImageU16 raw = ReadImageU16(path);
  ImageF image(raw.width(), raw.height());
  for (std::size_t i = 0; i < raw.num_values(); ++i) {
    image.data()[i] = static_cast<float>(raw.data()[i]);
  }
  return image;
}

}  // namespace

PhotometricCalibration::PhotometricCalibration() : inverse_response_(kNumRawValues) {
  for (int i = 0; i < kNumRawValues; ++i) inverse_response_[i] = static_cast<float>(i);
}

PhotometricCalibration PhotometricCalibration::Load(const std::string& response_path,
                                                    const std::string& vignette_path, int width,
                                                    int height) {
  PhotometricCalibration calibration;
  if (!response_path.empty()) {
    calibration.SetResponse(ReadResponseFile(response_path), response_path, 1);
  }
  if (!vignette_path.empty()) {
    ImageF vignette = ReadVignetteImage(vignette_path);
    if (width > 0 && height > 0 && !vignette.SameSize(width, height)) {
      throw InputError(vignette_path, "vignette is " + std::to_string(vignette.width()) + "x" +
                                          std::to_string(vignette.height()) +
                                          " but the camera's input size is " +
                                          std::to_string(width) + "x" + std::to_string(height));
    }
    calibration.SetVignette(std::move(vignette), vignette_path);
  }
  return calibration;
}

PhotometricCalibration PhotometricCalibration::FromValues(std::vector<float> inverse_response,
                                                          ImageF vignette,
                                                          const std::string& source) {
  PhotometricCalibration calibration;
  if (!inverse_response.empty()) calibration.SetResponse(std::move(inverse_response), source, 0);
  if (!vignette.empty()) calibration.SetVignette(std::move(vignette), source);
  return calibration;
}

// DSO's normalization: G ← 255 (G − G[0]) / (G[last] − G[0]), so that G maps the raw range
// onto [0, 255] and corrected images keep the scale of raw ones.
void PhotometricCalibration::SetResponse(std::vector<float> values, const std::string& source,
                                         int line) {
  auto fail = [&](const std::string& problem) {
    if (line > 0) throw InputError(source, line, problem);
    throw InputError(source, problem);
  };
  if (values.size() < kNumRawValues) {
    fail("inverse response has " + std::to_string(values.size()) +
         " values; expected at least 256 (one per 8-bit intensity)");
  }
  for (std::size_t i = 0; i + 1 < values.size(); ++i) {
    if (!(values[i + 1] > values[i])) {
      std::ostringstream problem;
      problem << "inverse response must be strictly increasing, but value " << i + 2 << " ("
              << values[i + 1] << ") does not exceed value " << i + 1 << " (" << values[i] << ")";
      fail(problem.str());
    }
  }
  const double first = values.front();
  const double range = static_cast<double>(values.back()) - first;
  for (float& value : values)
    value = static_cast<float>(255.0 * (static_cast<double>(value) - first) / range);
  inverse_response_ = std::move(values);
  has_response_ = true;
}

void PhotometricCalibration::SetVignette(ImageF vignette, const std::string& source) {
  float max_value = 0.0f;
  for (std::size_t i = 0; i < vignette.num_values(); ++i) {
    const float value = vignette.data()[i];
    if (!(std::isfinite(value) && value >= 0.0f)) {
      throw InputError(source, "vignette values must be finite and non-negative");
    }
    max_value = std::max(max_value, value);
  }
  if (!(max_value > 0.0f)) throw InputError(source, "vignette is all zero");
  inverse_vignette_ = ImageF(vignette.width(), vignette.height());
  for (std::size_t i = 0; i < vignette.num_values(); ++i) {
    float& value = vignette.data()[i];
    value /= max_value;
    inverse_vignette_.data()[i] = value > 0.0f ? 1.0f / value : 0.0f;
  }
  vignette_ = std::move(vignette);
  vignette_source_ = source;
}

template <int C>
Image<float, C> PhotometricCalibration::CorrectImpl(const Image<std::uint8_t, C>& raw) const {
  if (has_vignette() && !raw.SameSize(vignette_)) {
    throw InputError(vignette_source_, "vignette is " + std::to_string(vignette_.width()) + "x" +
                                           std::to_string(vignette_.height()) +
                                           " but the image is " + std::to_string(raw.width()) +
                                           "x" + std::to_string(raw.height()));
  }
  Image<float, C> result(raw.width(), raw.height());
  const std::uint8_t* in = raw.data();
  float* out = result.data();
  const float* g = inverse_response_.data();
  if (!has_vignette()) {
    for (std::size_t i = 0; i < raw.num_values(); ++i) out[i] = g[in[i]];
    return result;
  }
  const float* inverse_v = inverse_vignette_.data();
  for (std::size_t p = 0; p < raw.num_pixels(); ++p) {
    for (int c = 0; c < C; ++c) out[p * C + c] = g[in[p * C + c]] * inverse_v[p];
  }
  return result;
}

ImageF PhotometricCalibration::Correct(const ImageU8& raw) const { return CorrectImpl(raw); }

ImageRgbF PhotometricCalibration::CorrectRgb(const ImageRgb8& raw) const {
  return CorrectImpl(raw);
}

}  // namespace mgso
