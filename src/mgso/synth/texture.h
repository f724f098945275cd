#pragma once
// A surface texture: an RGB reflectance image with its mip chain, mapped onto surfaces by
// their own 2D coordinates in metres, so that its texel density is physical and the same on
// every surface that uses it.
//
// Sampling is trilinear (bilinear in the two mip levels around the requested level of
// detail, then linear between them), with the level chosen from the footprint of the sample
// on the surface: distant and grazing surfaces are pre-filtered instead of aliasing, and the
// filter changes continuously with distance, so the brightness of a surface point does not
// jump between frames.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mgso/image/image.h"

namespace mgso::synth {

class Texture {
 public:
  // Largest footprint elongation the filter follows: beyond it the level is chosen from
  // major axis / kMaxAnisotropy, trading a little aliasing along the major axis (which the
  // renderer's supersampling averages) for keeping grazing floors from blurring out.
  static constexpr float kMaxAnisotropy = 2.0f;

  Texture() = default;
  // `image` is the finest level (reflectance in [0, 1]); its width and height must be powers
  // of two. It covers width_m × height_m metres of surface. A wrapping texture repeats
  // beyond that (tileable textures); a clamped one (a poster) repeats its border texels.
  Texture(std::string name, const ImageRgbF& image, double width_m, double height_m, bool wrap);

  const std::string& name() const { return name_; }
  int width() const { return levels_.empty() ? 0 : levels_[0].width; }
  int height() const { return levels_.empty() ? 0 : levels_[0].height; }
  int num_levels() const { return static_cast<int>(levels_.size()); }
  double width_m() const { return width_m_; }
  double height_m() const { return height_m_; }
  bool wrap() const { return wrap_; }
  // Bytes held by all levels.
  std::size_t memory_bytes() const;

  // Level of detail for a sample whose footprint on the surface spans the vectors
  // duv_dx and duv_dy (metres, the change of (u, v) across the sample's extent in x and y).
  float LevelOfDetail(const Eigen::Vector2d& duv_dx, const Eigen::Vector2d& duv_dy) const;

  // Trilinear sample at surface coordinates (u, v) in metres, at level of detail `lod`
  // (0 = finest; clamped to the chain). Texel centres of level l lie at
  // ((i + 0.5) · 2^l · texel_u, (j + 0.5) · 2^l · texel_v).
  Eigen::Array3f Sample(double u, double v, float lod) const;

  // Bilinear sample of one level (for tests and level-0 magnification).
  Eigen::Array3f SampleLevel(double u, double v, int level) const;

  // The level as an image (for tests and for writing textures out to look at them).
  ImageRgbF LevelImage(int level) const;

 private:
  struct Level {
    int width = 0;
    int height = 0;
    std::vector<float> texels;  // [height, width, 4]: RGB and a pad for 4-wide loads
    double texels_per_m_u = 0.0;
    double texels_per_m_v = 0.0;
  };

  Eigen::Array4f Bilinear(const Level& level, double x, double y) const;

  std::string name_;
  std::vector<Level> levels_;
  double width_m_ = 0.0;
  double height_m_ = 0.0;
  double texels_per_m_u_ = 0.0;  // level 0
  double texels_per_m_v_ = 0.0;
  bool wrap_ = true;
};

}  // namespace mgso::synth
