#include "mgso/synth/canvas.h"

#include "mgso/util/error.h"

namespace mgso::synth {

Canvas::Canvas(int width, int height, bool wrap, const Colour& fill)
    : width_(width), height_(height), wrap_(wrap) {
  MGSO_CHECK(width > 0 && height > 0, "bad canvas size " << width << "x" << height);
  pixels_.assign(static_cast<std::size_t>(width) * height, fill);
}

void Canvas::DrawLine(double x0, double y0, double x1, double y1, double width,
                      const Colour& colour, float opacity) {
  const double r = 0.5 * width;
  const double dx = x1 - x0;
  const double dy = y1 - y0;
  const double length2 = dx * dx + dy * dy;
  ForRect(std::min(x0, x1) - r - 1.0, std::min(y0, y1) - r - 1.0, std::max(x0, x1) + r + 1.0,
          std::max(y0, y1) + r + 1.0, [&](int ux, int uy, int x, int y, float) {
            const double px = ux + 0.5 - x0;
            const double py = uy + 0.5 - y0;
            const double s =
                length2 > 0.0 ? std::clamp((px * dx + py * dy) / length2, 0.0, 1.0) : 0.0;
            const double d = std::hypot(px - s * dx, py - s * dy) - r;
            const float coverage = static_cast<float>(std::clamp(0.5 - d, 0.0, 1.0));
            if (coverage <= 0.0f) return;
            Colour& c = at(x, y);
            c += opacity * coverage * (colour - c);
          });
}

void Canvas::MultiplyRect(double x0, double y0, double x1, double y1, float factor) {
  ForRect(x0, y0, x1, y1, [&](int, int, int x, int y, float coverage) {
    at(x, y) *= 1.0f + coverage * (factor - 1.0f);
  });
}

void Canvas::Blur(double sigma) {
  if (!(sigma > 0.05)) return;
  const int radius = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<float> kernel(static_cast<std::size_t>(2 * radius + 1));
  float sum = 0.0f;
  for (int i = -radius; i <= radius; ++i) {
    kernel[i + radius] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
    sum += kernel[i + radius];
  }
  for (float& k : kernel) k /= sum;
  auto index = [&](int i, int n) {
    if (wrap_) return ((i % n) + n) % n;
    return std::clamp(i, 0, n - 1);
  };
  std::vector<Colour> line;
  // Rows.
  line.resize(static_cast<std::size_t>(width_));
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      Colour acc = Colour::Zero();
      for (int k = -radius; k <= radius; ++k)
        acc += kernel[k + radius] * at(index(x + k, width_), y);
      line[x] = acc;
    }
    for (int x = 0; x < width_; ++x) at(x, y) = line[x];
  }
  // Columns.
  line.resize(static_cast<std::size_t>(height_));
  for (int x = 0; x < width_; ++x) {
    for (int y = 0; y < height_; ++y) {
      Colour acc = Colour::Zero();
      for (int k = -radius; k <= radius; ++k) {
        acc += kernel[k + radius] * at(x, index(y + k, height_));
      }
      line[y] = acc;
    }
    for (int y = 0; y < height_; ++y) at(x, y) = line[y];
  }
}

ImageRgbF Canvas::ToImage() const {
  ImageRgbF image(width_, height_);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const Colour c = at(x, y).max(0.0f).min(1.0f);
      for (int ch = 0; ch < 3; ++ch) image(x, y, ch) = c[ch];
    }
  }
  return image;
}

}  // namespace mgso::synth
