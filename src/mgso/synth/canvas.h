#pragma once
// A float RGB image that procedural textures are painted on. Coordinates are in texels,
// texel (i, j) covering [i, i + 1) × [j, j + 1). Shapes are anti-aliased by their exact
// (rectangles) or linearised (discs, lines) coverage of each texel, so that edges painted
// into a texture are as sharp as the texel size and no sharper: the mip chain and the
// renderer's filtering then see band-limited content, as a camera does.
//
// With `wrap`, shapes that cross an edge continue on the opposite edge and blurs wrap, so
// the result tiles seamlessly.

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "mgso/image/image.h"

namespace mgso::synth {

class Canvas {
 public:
  using Colour = Eigen::Array3f;

  Canvas(int width, int height, bool wrap, const Colour& fill = Colour::Zero());

  int width() const { return width_; }
  int height() const { return height_; }
  bool wrap() const { return wrap_; }
  Colour& at(int x, int y) { return pixels_[static_cast<std::size_t>(y) * width_ + x]; }
  const Colour& at(int x, int y) const { return pixels_[static_cast<std::size_t>(y) * width_ + x]; }

  // fn(x, y, colour&) for every texel, in row order.
  template <typename F>
  void ForEach(F&& fn) {
    for (int y = 0; y < height_; ++y) {
      for (int x = 0; x < width_; ++x) fn(x, y, at(x, y));
    }
  }

  // Blends colour_at(x, y) (texel-centre coordinates) into [x0, x1) × [y0, y1) with weight
  // opacity × coverage.
  template <typename ColourAt>
  void FillRectWith(double x0, double y0, double x1, double y1, ColourAt&& colour_at,
                    float opacity = 1.0f);
  void FillRect(double x0, double y0, double x1, double y1, const Colour& colour,
                float opacity = 1.0f) {
    FillRectWith(
        x0, y0, x1, y1, [&](double, double) { return colour; }, opacity);
  }

  // Disc of radius r around (cx, cy).
  template <typename ColourAt>
  void FillDiscWith(double cx, double cy, double r, ColourAt&& colour_at, float opacity = 1.0f);
  void FillDisc(double cx, double cy, double r, const Colour& colour, float opacity = 1.0f) {
    FillDiscWith(
        cx, cy, r, [&](double, double) { return colour; }, opacity);
  }

  // A stroke of the given width from (x0, y0) to (x1, y1) with round caps.
  void DrawLine(double x0, double y0, double x1, double y1, double width, const Colour& colour,
                float opacity = 1.0f);

  // Multiplies every texel of [x0, x1) × [y0, y1) by factor (blended by coverage): shading
  // such as grooves, shadows and dirt.
  void MultiplyRect(double x0, double y0, double x1, double y1, float factor);

  // Separable Gaussian blur (wraps for a wrapping canvas, clamps otherwise).
  void Blur(double sigma);

  ImageRgbF ToImage() const;

 private:
  // Calls fn(ix, iy, coverage) for texels overlapping [x0, x1) × [y0, y1); ix, iy wrapped
  // (or clipped) into the canvas.
  template <typename F>
  void ForRect(double x0, double y0, double x1, double y1, F&& fn);
  int WrapX(int x) const { return ((x % width_) + width_) % width_; }
  int WrapY(int y) const { return ((y % height_) + height_) % height_; }

  int width_;
  int height_;
  bool wrap_;
  std::vector<Colour> pixels_;
};

// ---------------------------------------------------------------------------------------

template <typename F>
void Canvas::ForRect(double x0, double y0, double x1, double y1, F&& fn) {
  if (!(x1 > x0) || !(y1 > y0)) return;
  if (!wrap_) {
    x0 = std::max(x0, 0.0);
    y0 = std::max(y0, 0.0);
    x1 = std::min(x1, static_cast<double>(width_));
    y1 = std::min(y1, static_cast<double>(height_));
    if (!(x1 > x0) || !(y1 > y0)) return;
  } else {
    // A shape larger than the canvas would paint texels twice.
    x1 = std::min(x1, x0 + width_);
    y1 = std::min(y1, y0 + height_);
  }
  const int ix0 = static_cast<int>(std::floor(x0));
  const int iy0 = static_cast<int>(std::floor(y0));
  const int ix1 = static_cast<int>(std::ceil(x1));
  const int iy1 = static_cast<int>(std::ceil(y1));
  for (int iy = iy0; iy < iy1; ++iy) {
    const double cy = std::min(y1, iy + 1.0) - std::max(y0, static_cast<double>(iy));
    const int y = wrap_ ? WrapY(iy) : iy;
    for (int ix = ix0; ix < ix1; ++ix) {
      const double cx = std::min(x1, ix + 1.0) - std::max(x0, static_cast<double>(ix));
      fn(ix, iy, wrap_ ? WrapX(ix) : ix, y, static_cast<float>(cx * cy));
    }
  }
}

template <typename ColourAt>
void Canvas::FillRectWith(double x0, double y0, double x1, double y1, ColourAt&& colour_at,
                          float opacity) {
  ForRect(x0, y0, x1, y1, [&](int ux, int uy, int x, int y, float coverage) {
    const float w = opacity * coverage;
    Colour& c = at(x, y);
    c += w * (colour_at(ux + 0.5, uy + 0.5) - c);
  });
}

template <typename ColourAt>
void Canvas::FillDiscWith(double cx, double cy, double r, ColourAt&& colour_at, float opacity) {
  ForRect(cx - r - 1.0, cy - r - 1.0, cx + r + 1.0, cy + r + 1.0,
          [&](int ux, int uy, int x, int y, float) {
            const double px = ux + 0.5;
            const double py = uy + 0.5;
            const double d = std::hypot(px - cx, py - cy) - r;
            const float coverage = static_cast<float>(std::clamp(0.5 - d, 0.0, 1.0));
            if (coverage <= 0.0f) return;
            Colour& c = at(x, y);
            c += opacity * coverage * (colour_at(px, py) - c);
          });
}

}  // namespace mgso::synth
