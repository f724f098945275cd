#include "mgso/odometry/front_end/frame_preparer.h"

#include <algorithm>
#include <cmath>

#include "mgso/image/convert.h"
#include "mgso/util/error.h"

namespace mgso::odometry {
namespace {

ImageU8 RgbToGrayU8(const ImageRgb8& rgb) {
  const ImageF gray = RgbToGray(rgb);
  return ToU8(gray);
}

}  // namespace

std::vector<float> ResponseDerivative(const std::vector<float>& inverse_response) {
  // B(I) = G⁻¹(I): sample the inverse by walking the increasing table G.
  const int n = static_cast<int>(inverse_response.size());
  std::vector<float> response(257, 0.0f);
  int r = 0;
  for (int i = 0; i <= 256; ++i) {
    const float irradiance = std::min(static_cast<float>(i), inverse_response.back());
    while (r + 1 < n - 1 && inverse_response[r + 1] < irradiance) ++r;
    const float g0 = inverse_response[r];
    const float g1 = inverse_response[std::min(r + 1, n - 1)];
    const float t = g1 > g0 ? std::clamp((irradiance - g0) / (g1 - g0), 0.0f, 1.0f) : 0.0f;
    // Raw values on the table's scale (n entries over [0, 255]).
    response[i] = (static_cast<float>(r) + t) * 255.0f / static_cast<float>(n - 1);
  }
  std::vector<float> derivative(256);
  for (int i = 0; i < 256; ++i) {
    const int c = std::clamp(i, 5, 250);
    derivative[i] = response[c + 1] - response[c];
  }
  return derivative;
}

FramePreparer::FramePreparer(const io::SequenceInfo& info)
    : undistorter_(info.calibration.input, info.calibration.output, {},
                   info.calibration_source.empty() ? info.path.string() : info.calibration_source),
      photometric_(info.photometric) {
  if (photometric_.has_response()) {
    gradient_weight_ = ResponseDerivative(photometric_.inverse_response());
  }
}

void FramePreparer::CheckSize(const io::Frame& frame) const {
  const Camera& input = undistorter_.input();
  if (!frame.rgb.SameSize(input.width, input.height)) {
    throw InputError(frame.source, "image is " + std::to_string(frame.rgb.width()) + "x" +
                                       std::to_string(frame.rgb.height()) + " but the camera is " +
                                       std::to_string(input.width) + "x" +
                                       std::to_string(input.height));
  }
}

ImageRgb8 FramePreparer::UndistortRgb(const io::Frame& frame) const {
  CheckSize(frame);
  return undistorter_.is_identity() ? frame.rgb : undistorter_.Undistort(frame.rgb);
}

PreparedFrame FramePreparer::Prepare(const io::Frame& frame) const {
  PreparedFrame prepared;
  prepared.id = frame.index;
  prepared.timestamp = frame.timestamp;
  prepared.has_exposure = frame.exposure_ms.has_value();
  prepared.exposure = frame.exposure_ms.value_or(1.0);
  prepared.world_from_cam = frame.world_from_cam;
  prepared.rgb = UndistortRgb(frame);

  // Photometric correction works on the raw 8-bit values (the response is a table over
  // them), before undistortion, as DSO does.
  ImageF intensity = photometrically_calibrated() ? photometric_.Correct(RgbToGrayU8(frame.rgb))
                                                  : RgbToGray(frame.rgb);
  if (!undistorter_.is_identity()) intensity = undistorter_.Undistort(intensity);
  prepared.pyramid = BuildFramePyramid(intensity, undistorter_.output(), 0,
                                       gradient_weight_.empty() ? nullptr : &gradient_weight_);
  return prepared;
}

}  // namespace mgso::odometry
