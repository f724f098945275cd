#include "mgso/synth/texture.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "mgso/util/error.h"

namespace mgso::synth {
namespace {

bool IsPowerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

}  // namespace

Texture::Texture(std::string name, const ImageRgbF& image, double width_m, double height_m,
                 bool wrap)
    : name_(std::move(name)), width_m_(width_m), height_m_(height_m), wrap_(wrap) {
  MGSO_CHECK(IsPowerOfTwo(image.width()) && IsPowerOfTwo(image.height()),
             "texture " << name_ << ": size " << image.width() << "x" << image.height()
                        << " is not a power of two");
  MGSO_CHECK(width_m > 0.0 && height_m > 0.0, "texture " << name_ << ": bad extent");
  texels_per_m_u_ = image.width() / width_m;
  texels_per_m_v_ = image.height() / height_m;

  Level level0;
  level0.width = image.width();
  level0.height = image.height();
  level0.texels.resize(static_cast<std::size_t>(level0.width) * level0.height * 4);
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      float* t = &level0.texels[(static_cast<std::size_t>(y) * level0.width + x) * 4];
      for (int c = 0; c < 3; ++c) t[c] = image(x, y, c);
      t[3] = 0.0f;
    }
  }
  levels_.push_back(std::move(level0));

  // Box-filtered 2×2 reduction: level l+1 texel i covers level-l texels 2i and 2i+1, so the
  // texel-centre rule of Sample() holds at every level. Once one axis reaches 1 texel it
  // stays 1 and only the other is halved.
  while (levels_.back().width > 1 || levels_.back().height > 1) {
    const Level& fine = levels_.back();
    Level coarse;
    coarse.width = std::max(1, fine.width / 2);
    coarse.height = std::max(1, fine.height / 2);
    coarse.texels.assign(static_cast<std::size_t>(coarse.width) * coarse.height * 4, 0.0f);
    const int sx = fine.width > 1 ? 2 : 1;
    const int sy = fine.height > 1 ? 2 : 1;
    const float weight = 1.0f / static_cast<float>(sx * sy);
    for (int y = 0; y < coarse.height; ++y) {
      for (int x = 0; x < coarse.width; ++x) {
        float* out = &coarse.texels[(static_cast<std::size_t>(y) * coarse.width + x) * 4];
        for (int dy = 0; dy < sy; ++dy) {
          for (int dx = 0; dx < sx; ++dx) {
            const float* in =
                &fine.texels[(static_cast<std::size_t>(y * sy + dy) * fine.width + x * sx + dx) *
                             4];
            for (int c = 0; c < 4; ++c) out[c] += weight * in[c];
          }
        }
      }
    }
    levels_.push_back(std::move(coarse));
  }
  for (Level& level : levels_) {
    level.texels_per_m_u = level.width / width_m_;
    level.texels_per_m_v = level.height / height_m_;
  }
}

std::size_t Texture::memory_bytes() const {
  std::size_t bytes = 0;
  for (const Level& level : levels_) bytes += level.texels.size() * sizeof(float);
  return bytes;
}

float Texture::LevelOfDetail(const Eigen::Vector2d& duv_dx, const Eigen::Vector2d& duv_dy) const {
  // The footprint in level-0 texels: its axes have lengths |a| and |b|; its minor axis is
  // about area / major.
  const double ax = duv_dx.x() * texels_per_m_u_;
  const double ay = duv_dx.y() * texels_per_m_v_;
  const double bx = duv_dy.x() * texels_per_m_u_;
  const double by = duv_dy.y() * texels_per_m_v_;
  const double la = std::sqrt(ax * ax + ay * ay);
  const double lb = std::sqrt(bx * bx + by * by);
  const double major = std::max(la, lb);
  if (!(major > 1e-12)) return 0.0f;
  const double minor = std::abs(ax * by - ay * bx) / major;
  const double width = std::max(minor, major / static_cast<double>(kMaxAnisotropy));
  return width <= 1.0 ? 0.0f : static_cast<float>(std::log2(width));
}

Eigen::Array4f Texture::Bilinear(const Level& level, double x, double y) const {
  const double xf = std::floor(x);
  const double yf = std::floor(y);
  const float wx = static_cast<float>(x - xf);
  const float wy = static_cast<float>(y - yf);
  int x0 = 0;
  int x1 = 0;
  int y0 = 0;
  int y1 = 0;
  if (wrap_) {
    // Power-of-two sizes: wrapping is a mask (two's complement handles negatives).
    const int mx = level.width - 1;
    const int my = level.height - 1;
    const auto ix = static_cast<long long>(xf);
    const auto iy = static_cast<long long>(yf);
    x0 = static_cast<int>(ix & mx);
    x1 = static_cast<int>((ix + 1) & mx);
    y0 = static_cast<int>(iy & my);
    y1 = static_cast<int>((iy + 1) & my);
  } else {
    // Clamp to the edge texels (the bound keeps the integer conversion in range).
    const auto ix = static_cast<int>(std::clamp(xf, -2.0, static_cast<double>(level.width)));
    const auto iy = static_cast<int>(std::clamp(yf, -2.0, static_cast<double>(level.height)));
    x0 = std::clamp(ix, 0, level.width - 1);
    x1 = std::clamp(ix + 1, 0, level.width - 1);
    y0 = std::clamp(iy, 0, level.height - 1);
    y1 = std::clamp(iy + 1, 0, level.height - 1);
  }
  const float* base = level.texels.data();
  const std::size_t w = static_cast<std::size_t>(level.width);
  using Map = Eigen::Map<const Eigen::Array4f>;
  const Eigen::Array4f t00 = Map(base + (y0 * w + x0) * 4);
  const Eigen::Array4f t10 = Map(base + (y0 * w + x1) * 4);
  const Eigen::Array4f t01 = Map(base + (y1 * w + x0) * 4);
  const Eigen::Array4f t11 = Map(base + (y1 * w + x1) * 4);
  const Eigen::Array4f top = t00 + wx * (t10 - t00);
  const Eigen::Array4f bottom = t01 + wx * (t11 - t01);
  return top + wy * (bottom - top);
}

Eigen::Array3f Texture::SampleLevel(double u, double v, int level) const {
  level = std::clamp(level, 0, num_levels() - 1);
  const Level& l = levels_[level];
  return Bilinear(l, u * l.texels_per_m_u - 0.5, v * l.texels_per_m_v - 0.5).head<3>();
}

Eigen::Array3f Texture::Sample(double u, double v, float lod) const {
  const float max_lod = static_cast<float>(num_levels() - 1);
  lod = std::clamp(lod, 0.0f, max_lod);
  const int l0 = static_cast<int>(lod);
  const float f = lod - static_cast<float>(l0);
  const Level& fine = levels_[l0];
  const Eigen::Array4f a =
      Bilinear(fine, u * fine.texels_per_m_u - 0.5, v * fine.texels_per_m_v - 0.5);
  if (f <= 0.0f || l0 + 1 >= num_levels()) return a.head<3>();
  const Level& coarse = levels_[l0 + 1];
  const Eigen::Array4f b =
      Bilinear(coarse, u * coarse.texels_per_m_u - 0.5, v * coarse.texels_per_m_v - 0.5);
  return (a + f * (b - a)).head<3>();
}

ImageRgbF Texture::LevelImage(int level) const {
  const Level& l = levels_.at(static_cast<std::size_t>(level));
  ImageRgbF image(l.width, l.height);
  for (int y = 0; y < l.height; ++y) {
    for (int x = 0; x < l.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        image(x, y, c) = l.texels[(static_cast<std::size_t>(y) * l.width + x) * 4 + c];
      }
    }
  }
  return image;
}

}  // namespace mgso::synth
