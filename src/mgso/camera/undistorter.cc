#include "mgso/camera/undistorter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

#include "mgso/util/error.h"

namespace mgso {
namespace {

// Source positions this far (in input pixels) outside [0, w − 1] still count as inside and
// are clamped: it absorbs the rounding between the crop's extents, found with a strict test,
// and the border samples and remap computed from them.
constexpr double kEdgeTolerance = 1e-6;

// The crop's first search walks out from the optical axis in steps of this many normalized
// units up to kMaxCropExtent (tan 88.9°), then bisects the last step.
constexpr double kCropSearchStep = 1e-3;
constexpr double kMaxCropExtent = 50.0;
constexpr int kMaxCropShrinkSteps = 10000;

// Where the undistorted normalized point (x, y) lands in the input image, if it lands
// inside [−tolerance, w − 1 + tolerance] × [−tolerance, h − 1 + tolerance] (then clamped).
bool SourcePixel(const Camera& input, double x, double y, double tolerance,
                 Eigen::Vector2d* pixel) {
  if (!Project(input, Eigen::Vector3d(x, y, 1.0), pixel)) return false;
  const double max_x = input.width - 1.0;
  const double max_y = input.height - 1.0;
  if (!(pixel->x() >= -tolerance && pixel->y() >= -tolerance && pixel->x() <= max_x + tolerance &&
        pixel->y() <= max_y + tolerance)) {
    return false;
  }
  pixel->x() = std::clamp(pixel->x(), 0.0, max_x);
  pixel->y() = std::clamp(pixel->y(), 0.0, max_y);
  return true;
}

bool SourceValid(const Camera& input, double x, double y, double tolerance = kEdgeTolerance) {
  Eigen::Vector2d pixel;
  return SourcePixel(input, x, y, tolerance, &pixel);
}

// Largest t such that every point s·direction, s in [0, t], lands strictly inside the input
// (up to the search step): the extent of the valid region along half a centre line.
double ValidExtent(const Camera& input, const Eigen::Vector2d& direction) {
  double last_valid = 0.0;
  for (double t = kCropSearchStep; t <= kMaxCropExtent; t += kCropSearchStep) {
    const Eigen::Vector2d p = t * direction;
    if (!SourceValid(input, p.x(), p.y(), /*tolerance=*/0.0)) {
      double lo = last_valid;
      double hi = t;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        const Eigen::Vector2d q = mid * direction;
        (SourceValid(input, q.x(), q.y(), /*tolerance=*/0.0) ? lo : hi) = mid;
      }
      return lo;
    }
    last_valid = t;
  }
  return last_valid;
}

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace

UndistortSpec UndistortSpec::Crop(int width, int height) {
  UndistortSpec spec;
  spec.mode = Mode::kCrop;
  spec.width = width;
  spec.height = height;
  return spec;
}

UndistortSpec UndistortSpec::None(int width, int height) {
  UndistortSpec spec = Crop(width, height);
  spec.mode = Mode::kNone;
  return spec;
}

UndistortSpec UndistortSpec::Intrinsics(int width, int height, double fx, double fy, double cx,
                                        double cy) {
  UndistortSpec spec = Crop(width, height);
  spec.mode = Mode::kIntrinsics;
  spec.fx = fx;
  spec.fy = fy;
  spec.cx = cx;
  spec.cy = cy;
  return spec;
}

void UndistortSpec::Validate(const std::string& source) const {
  if (width < 2 || height < 2) {
    throw InputError(source,
                     "output size " + SizeText(width, height) + " must be at least 2x2 pixels");
  }
  if (mode == Mode::kIntrinsics) {
    PinholeCamera camera{width, height, fx, fy, cx, cy};
    camera.Validate(source);
  }
}

Undistorter::Undistorter(const Camera& input, const UndistortSpec& spec, const Options& options,
                         const std::string& source)
    : input_(input), spec_(spec), options_(options) {
  if (input.width < 2 || input.height < 2) {
    throw InputError(source, "input size " + SizeText(input.width, input.height) +
                                 " must be at least 2x2 pixels");
  }
  const Eigen::Vector4d k = Intrinsics(input);
  PinholeCamera{input.width, input.height, k[0], k[1], k[2], k[3]}.Validate(source);
  spec.Validate(source);
  ComputeOutputCamera(source);
  ComputeRemap();
}

void Undistorter::ComputeOutputCamera(const std::string& source) {
  const Eigen::Vector4d k = Intrinsics(input_);
  const PinholeCamera input_pinhole{input_.width, input_.height, k[0], k[1], k[2], k[3]};
  switch (spec_.mode) {
    case UndistortSpec::Mode::kNone:
      if (spec_.width != input_.width || spec_.height != input_.height) {
        throw InputError(source, "output mode 'none' needs the output size (" +
                                     SizeText(spec_.width, spec_.height) +
                                     ") to equal the input size (" +
                                     SizeText(input_.width, input_.height) + ")");
      }
      output_ = input_pinhole;
      break;
    case UndistortSpec::Mode::kIntrinsics:
      output_ = {spec_.width, spec_.height, spec_.fx, spec_.fy, spec_.cx, spec_.cy};
      break;
    case UndistortSpec::Mode::kCrop:
      ComputeCrop(source);
      break;
  }
  // A pinhole input seen by (numerically) the same camera: pass it through unchanged.
  if (IsPinhole(input_) && output_.width == input_.width && output_.height == input_.height) {
    const double tolerance = 1e-9 * std::max(input_pinhole.fx, input_pinhole.fy);
    const Eigen::Vector4d difference(output_.fx - input_pinhole.fx, output_.fy - input_pinhole.fy,
                                     output_.cx - input_pinhole.cx, output_.cy - input_pinhole.cy);
    if (difference.cwiseAbs().maxCoeff() <= tolerance) {
      output_ = input_pinhole;
      identity_ = true;
    }
  }
}

// DSO's crop (the method of its makeOptimalK_crop): (1) the extent of the valid region along
// the two centre lines x = 0 and y = 0 of the normalized undistorted plane bounds the
// rectangle, since the rectangle's sides cross those lines; (2) while some point of the
// rectangle's border (sampled at the output pixels) falls outside the input image, shrink
// the sides that have such points by kCropShrinkFactor; when both a vertical and a
// horizontal side fail, shrink only the wider dimension (DSO) or both, as
// Options::crop_corner_rule says. The output pixels then map the rectangle onto the output size:
// fx = (w − 1) / (max_x − min_x), cx = −min_x fx (and the same for y).
void Undistorter::ComputeCrop(const std::string& source) {
  if (!SourceValid(input_, 0.0, 0.0)) {
    const Eigen::Vector4d k = Intrinsics(input_);
    std::ostringstream problem;
    problem << "output mode 'crop' needs the principal point (" << k[2] << ", " << k[3]
            << ") inside the " << SizeText(input_.width, input_.height) << " input image";
    throw InputError(source, problem.str());
  }
  double min_x = -ValidExtent(input_, {-1.0, 0.0});
  double max_x = ValidExtent(input_, {1.0, 0.0});
  double min_y = -ValidExtent(input_, {0.0, -1.0});
  double max_y = ValidExtent(input_, {0.0, 1.0});

  const int w = spec_.width;
  const int h = spec_.height;
  bool converged = false;
  for (int step = 0; step < kMaxCropShrinkSteps && !converged; ++step) {
    bool left = false;
    bool right = false;
    bool top = false;
    bool bottom = false;
    for (int v = 0; v < h; ++v) {
      const double y = min_y + (max_y - min_y) * v / (h - 1.0);
      left = left || !SourceValid(input_, min_x, y);
      right = right || !SourceValid(input_, max_x, y);
    }
    for (int u = 0; u < w; ++u) {
      const double x = min_x + (max_x - min_x) * u / (w - 1.0);
      top = top || !SourceValid(input_, x, min_y);
      bottom = bottom || !SourceValid(input_, x, max_y);
    }
    if (options_.crop_corner_rule == Options::CropCornerRule::kWiderDimension && (left || right) &&
        (top || bottom)) {
      if (max_x - min_x > max_y - min_y) {
        top = bottom = false;
      } else {
        left = right = false;
      }
    }
    if (left) min_x *= kCropShrinkFactor;
    if (right) max_x *= kCropShrinkFactor;
    if (top) min_y *= kCropShrinkFactor;
    if (bottom) max_y *= kCropShrinkFactor;
    converged = !(left || right || top || bottom);
  }
  if (!converged || !(max_x - min_x > 0.0) || !(max_y - min_y > 0.0)) {
    throw InputError(source, "output mode 'crop' found no rectangle of valid pixels");
  }
  output_.width = w;
  output_.height = h;
  output_.fx = (w - 1.0) / (max_x - min_x);
  output_.fy = (h - 1.0) / (max_y - min_y);
  output_.cx = -min_x * output_.fx;
  output_.cy = -min_y * output_.fy;
}

void Undistorter::ComputeRemap() {
  const int w = output_.width;
  const int h = output_.height;
  samples_.assign(static_cast<std::size_t>(w) * h, Sample{-1, 0.0f, 0.0f});
  valid_mask_ = ImageU8(w, h, 0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      Eigen::Vector2d source;
      if (identity_) {
        source = Eigen::Vector2d(u, v);
      } else if (!InputPixel(Eigen::Vector2d(u, v), &source)) {
        continue;
      }
      // Top-left neighbour, kept one pixel from the right/bottom edge so that the 2×2
      // neighbourhood exists (a source on the edge then gets weight 1 on the edge pixel).
      const int x0 = std::min(static_cast<int>(source.x()), input_.width - 2);
      const int y0 = std::min(static_cast<int>(source.y()), input_.height - 2);
      Sample& sample = samples_[static_cast<std::size_t>(v) * w + u];
      sample.offset = y0 * input_.width + x0;
      sample.wx = static_cast<float>(source.x() - x0);
      sample.wy = static_cast<float>(source.y() - y0);
      valid_mask_(u, v) = 255;
    }
  }
}

bool Undistorter::InputPixel(const Eigen::Vector2d& output_pixel,
                             Eigen::Vector2d* input_pixel) const {
  const Eigen::Vector3d ray = output_.Unproject(output_pixel);
  return SourcePixel(input_, ray.x(), ray.y(), kEdgeTolerance, input_pixel);
}

bool Undistorter::OutputPixel(const Eigen::Vector2d& input_pixel,
                              Eigen::Vector2d* output_pixel) const {
  Eigen::Vector3d ray;
  if (!Unproject(input_, input_pixel, &ray)) return false;
  *output_pixel = output_.Project(ray);
  return true;
}

template <typename T, int C>
Image<T, C> Undistorter::Remap(const Image<T, C>& image) const {
  if (!image.SameSize(input_.width, input_.height)) {
    throw InputError("image", "size " + SizeText(image.width(), image.height()) +
                                  " differs from the camera calibration's input size " +
                                  SizeText(input_.width, input_.height));
  }
  if (identity_) return image;
  Image<T, C> result(output_.width, output_.height);
  const T* input = image.data();
  const std::ptrdiff_t row_stride = static_cast<std::ptrdiff_t>(input_.width) * C;
  T* out = result.data();
  for (std::size_t i = 0; i < samples_.size(); ++i, out += C) {
    const Sample& sample = samples_[i];
    if (sample.offset < 0) continue;  // Stays 0.
    const T* p = input + static_cast<std::ptrdiff_t>(sample.offset) * C;
    const float wx = sample.wx;
    const float wy = sample.wy;
    const float w00 = (1.0f - wx) * (1.0f - wy);
    const float w10 = wx * (1.0f - wy);
    const float w01 = (1.0f - wx) * wy;
    const float w11 = wx * wy;
    for (int c = 0; c < C; ++c) {
      const float value = w00 * static_cast<float>(p[c]) + w10 * static_cast<float>(p[C + c]) +
                          w01 * static_cast<float>(p[row_stride + c]) +
                          w11 * static_cast<float>(p[row_stride + C + c]);
      if constexpr (std::is_integral_v<T>) {
        out[c] = static_cast<T>(
            std::clamp(value + 0.5f, 0.0f, static_cast<float>(std::numeric_limits<T>::max())));
      } else {
        out[c] = static_cast<T>(value);
      }
    }
  }
  return result;
}

ImageU8 Undistorter::Undistort(const ImageU8& image) const { return Remap(image); }
ImageRgb8 Undistorter::Undistort(const ImageRgb8& image) const { return Remap(image); }
ImageF Undistorter::Undistort(const ImageF& image) const { return Remap(image); }
ImageRgbF Undistorter::Undistort(const ImageRgbF& image) const { return Remap(image); }

}  // namespace mgso
