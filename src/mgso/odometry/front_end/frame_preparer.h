#pragma once
// Turns dataset frames into odometry input (DSO's undistortion + makeImages): grey
// intensity from the RGB image, photometric correction (inverse response, vignette) on the
// raw image, undistortion to the output pinhole camera, and the intensity pyramid. The
// undistorted RGB image is kept for the mapper.

#include <vector>

#include "mgso/camera/photometric_calibration.h"
#include "mgso/camera/undistorter.h"
#include "mgso/io/dataset.h"
#include "mgso/odometry/front_end/frame.h"

namespace mgso::odometry {

class FramePreparer {
 public:
  // Builds the undistorter from the dataset's calibration (InputError if it is invalid).
  explicit FramePreparer(const io::SequenceInfo& info);

  // InputError naming the frame's file if the image has the wrong size.
  PreparedFrame Prepare(const io::Frame& frame) const;
  // The frame's colour image undistorted to camera(), as Prepare keeps it for the mapper
  // (same errors).
  ImageRgb8 UndistortRgb(const io::Frame& frame) const;

  const PinholeCamera& camera() const { return undistorter_.output(); }
  const Undistorter& undistorter() const { return undistorter_; }
  bool photometrically_calibrated() const {
    return photometric_.has_response() || photometric_.has_vignette();
  }

 private:
  void CheckSize(const io::Frame& frame) const;  // InputError: not the input camera's size

  Undistorter undistorter_;
  PhotometricCalibration photometric_;
  std::vector<float> gradient_weight_;  // B'(I) per intensity when a response is known
};

// DSO's getBGradOnly: the derivative of the response B = G⁻¹ at each corrected intensity
// 0..255 (clamped to [5, 250] where the table's ends are unreliable).
std::vector<float> ResponseDerivative(const std::vector<float>& inverse_response);

}  // namespace mgso::odometry
