#pragma once
// Rectification of a distorted camera's images to an undistorted pinhole camera, as DSO's
// camera.txt lines 3-4 specify it: a precomputed remap (for every output pixel, the input
// pixel it samples) applied with bilinear interpolation.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mgso/camera/camera_models.h"
#include "mgso/camera/pinhole_camera.h"
#include "mgso/image/image.h"

namespace mgso {

// The output camera (camera.txt lines 3 and 4).
struct UndistortSpec {
  enum class Mode {
    // Largest axis-aligned rectangle of valid undistorted pixels, scaled to width × height.
    kCrop,
    // Output intrinsics = the input's fx fy cx cy; width × height must be the input size.
    // A pinhole input is then passed through unchanged.
    kNone,
    // The given fx fy cx cy (absolute, in output pixels).
    kIntrinsics,
  };
  Mode mode = Mode::kCrop;
  int width = 0;  // Output size.
  int height = 0;
  double fx = 0.0;  // kIntrinsics only.
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;

  static UndistortSpec Crop(int width, int height);
  static UndistortSpec None(int width, int height);
  static UndistortSpec Intrinsics(int width, int height, double fx, double fy, double cx,
                                  double cy);

  // Throws InputError(source, ...) for a non-positive size or bad kIntrinsics values.
  void Validate(const std::string& source) const;
  bool operator==(const UndistortSpec&) const = default;
};

struct UndistorterOptions {
  // What the crop shrinks when both a vertical and a horizontal side of the rectangle
  // still have points outside the input (typically only near the corners).
  enum class CropCornerRule {
    // Only the dimension that is wider in normalized coordinates (DSO's rule, so that the
    // output camera matches DSO's). With strong pincushion distortion this can give up a
    // lot of field of view and make fx and fy differ (TUM RGB-D fr1 with k3: fx/fy = 1.33
    // and 21% less area than kBoth).
    kWiderDimension,
    // Every side that has outside points.
    kBoth,
  };
  CropCornerRule crop_corner_rule = CropCornerRule::kWiderDimension;
};

class Undistorter {
 public:
  // The crop's shrink factor per step (DSO's value: at most 0.5% of the extent is lost).
  static constexpr double kCropShrinkFactor = 0.995;

  using Options = UndistorterOptions;

  // Computes the output camera and the remap. `source` names the calibration in errors
  // (e.g. the camera.txt path). Throws InputError if the spec is invalid or inconsistent
  // with the input (kNone with another size, a crop whose principal point lies outside
  // the input image, an input or output narrower than 2 pixels).
  Undistorter(const Camera& input, const UndistortSpec& spec, const Options& options = {},
              const std::string& source = "camera calibration");

  const Camera& input() const { return input_; }
  const PinholeCamera& output() const { return output_; }
  const UndistortSpec& spec() const { return spec_; }
  const Options& options() const { return options_; }
  // True when the input is already this pinhole camera: Undistort() copies.
  bool is_identity() const { return identity_; }
  // Output-sized: 255 where the sampled input position lies inside the input image, else 0.
  const ImageU8& valid_mask() const { return valid_mask_; }

  // Input pixel that output pixel `output_pixel` sees; false if it lies outside the input
  // image or the model's domain.
  bool InputPixel(const Eigen::Vector2d& output_pixel, Eigen::Vector2d* input_pixel) const;
  // Output pixel that sees input pixel `input_pixel` (not checked against the output size);
  // false if the input model cannot unproject it.
  bool OutputPixel(const Eigen::Vector2d& input_pixel, Eigen::Vector2d* output_pixel) const;

  // Output-sized images; pixels whose source lies outside the input are 0. The input must
  // have the input camera's size (InputError otherwise).
  ImageU8 Undistort(const ImageU8& image) const;
  ImageRgb8 Undistort(const ImageRgb8& image) const;
  ImageF Undistort(const ImageF& image) const;
  ImageRgbF Undistort(const ImageRgbF& image) const;

 private:
  // Bilinear sample: top-left input pixel index (negative: invalid) and the weights of the
  // right and lower neighbours.
  struct Sample {
    std::int32_t offset;
    float wx;
    float wy;
  };

  void ComputeOutputCamera(const std::string& source);
  void ComputeCrop(const std::string& source);
  void ComputeRemap();
  template <typename T, int C>
  Image<T, C> Remap(const Image<T, C>& image) const;

  Camera input_;
  UndistortSpec spec_;
  Options options_;
  PinholeCamera output_;
  bool identity_ = false;
  std::vector<Sample> samples_;  // [output height × output width]
  ImageU8 valid_mask_;
};

}  // namespace mgso
