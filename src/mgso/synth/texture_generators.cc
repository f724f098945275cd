#include "mgso/synth/texture_generators.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "mgso/synth/canvas.h"
#include "mgso/synth/noise.h"
#include "mgso/util/options.h"

namespace mgso::synth {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// The power of two nearest (in log scale) to extent / texel, within [4, 4096].
int PowerOfTwoTexels(double extent_m, double texel_m) {
  const double n = extent_m / texel_m;
  int p = 4;
  while (p < 4096 && p * std::numbers::sqrt2 < n) p *= 2;
  return p;
}

float Smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// A tileable canvas of one period and the texels per metre along each axis.
struct Tile {
  Canvas canvas;
  double texels_per_m;
};

Tile MakeTile(const TextureResolution& res, const Colour& fill) {
  const int n = PowerOfTwoTexels(res.period_m, res.texel_m);
  return {Canvas(n, n, true, fill), n / res.period_m};
}

Texture TileTexture(const std::string& name, const Tile& tile, const TextureResolution& res) {
  return Texture(name, tile.canvas.ToImage(), res.period_m, res.period_m, /*wrap=*/true);
}

// A clamped canvas for a picture of width_m × height_m.
Canvas MakePictureCanvas(double width_m, double height_m, const TextureResolution& res,
                         const Colour& fill) {
  return Canvas(PowerOfTwoTexels(width_m, res.detail_texel_m),
                PowerOfTwoTexels(height_m, res.detail_texel_m), false, fill);
}

Texture PictureTexture(const std::string& name, const Canvas& canvas, double width_m,
                       double height_m) {
  return Texture(name, canvas.ToImage(), width_m, height_m, /*wrap=*/false);
}

// Fractal noise at texel (x, y) of a w × h canvas with `cells` lattice cells across.
float Fbm(const TileableNoise& noise, double x, double y, int w, int h, int cells_x, int cells_y,
          int octaves, float gain = 0.5f, int layer = 0) {
  FractalNoiseParams p;
  p.cells_x = cells_x;
  p.cells_y = cells_y;
  p.octaves = octaves;
  p.gain = gain;
  p.layer = layer;
  return FractalNoise(noise, x / w, y / h, p);
}

Colour JitterColour(const Colour& c, float relative, Rng& rng) {
  Colour out = c;
  const float common = static_cast<float>(rng.Uniform(-relative, relative));
  for (int i = 0; i < 3; ++i) {
    out[i] *= 1.0f + common + static_cast<float>(rng.Uniform(-0.3, 0.3)) * relative;
  }
  return out.max(0.0f).min(1.0f);
}

// A palette of related colours, as in photographs of real places: a few hues around a base
// hue plus one complementary accent, at mixed saturations and brightnesses.
std::vector<Colour> NaturalPalette(Rng& rng, int count) {
  std::vector<Colour> palette;
  const double base_hue = rng.Uniform(0.0, 360.0);
  for (int i = 0; i < count; ++i) {
    double hue = base_hue + rng.Uniform(-35.0, 35.0);
    if (i == count - 1) hue += 180.0;
    palette.push_back(Hsv(hue, rng.Uniform(0.15, 0.75), rng.Uniform(0.12, 0.92)));
  }
  return palette;
}

// Power-law radius for dead leaves: density ∝ r^-3 on [r_min, r_max] (scale invariance).
double DeadLeafRadius(Rng& rng, double r_min, double r_max) {
  const double a = 1.0 / (r_min * r_min);
  const double b = 1.0 / (r_max * r_max);
  return 1.0 / std::sqrt(a - rng.Uniform() * (a - b));
}

// Dead leaves covering the whole canvas (painted back to front, enough leaves that each texel
// is covered about four times over).
void PaintDeadLeaves(Canvas& canvas, const std::vector<Colour>& palette, Rng& rng) {
  const double w = canvas.width();
  const double h = canvas.height();
  // The smallest leaves are a few texels (finer detail is what the blur removes anyway); the
  // largest span a third of the picture.
  const double r_min = std::max(2.0, std::min(w, h) / 64.0);
  const double r_max = std::max(r_min * 2.0, 0.35 * std::min(w, h));
  // E[r²] for the r^-3 density: 2 ln(b/a) / (a^-2 - b^-2).
  const double mean_r2 =
      2.0 * std::log(r_max / r_min) / (1.0 / (r_min * r_min) - 1.0 / (r_max * r_max));
  const int count = static_cast<int>(std::min(80000.0, 4.0 * w * h / (std::numbers::pi * mean_r2)));
  for (int i = 0; i < count; ++i) {
    const double r = DeadLeafRadius(rng, r_min, r_max);
    const double cx = rng.Uniform(-r, w + r);
    const double cy = rng.Uniform(-r, h + r);
    const Colour base = JitterColour(
        palette[static_cast<std::size_t>(rng.UniformInt(0, static_cast<int>(palette.size()) - 1))],
        0.15f, rng);
    // A linear shading gradient across the leaf: surfaces in photographs are lit unevenly.
    const double g = rng.Uniform(0.0, 0.3);
    const double ga = rng.Uniform(0.0, kTwoPi);
    const double gx = g * std::cos(ga) / r;
    const double gy = g * std::sin(ga) / r;
    auto colour_at = [&](double px, double py) {
      const float s = static_cast<float>(1.0 + gx * (px - cx) + gy * (py - cy));
      return (base * s).max(0.0f).min(1.0f).eval();
    };
    if (rng.Bernoulli(0.55)) {
      canvas.FillDiscWith(cx, cy, r, colour_at);
    } else {
      const double aspect = rng.LogUniform(0.3, 3.0);
      const double rx = r * std::sqrt(aspect);
      const double ry = r / std::sqrt(aspect);
      canvas.FillRectWith(cx - rx, cy - ry, cx + rx, cy + ry, colour_at);
    }
  }
}

// Copies `source` into `target` at texel offset (x0, y0) (clipped).
void Paste(const Canvas& source, Canvas& target, int x0, int y0) {
  for (int y = 0; y < source.height(); ++y) {
    for (int x = 0; x < source.width(); ++x) {
      const int tx = x0 + x;
      const int ty = y0 + y;
      if (tx >= 0 && ty >= 0 && tx < target.width() && ty < target.height()) {
        target.at(tx, ty) = source.at(x, y);
      }
    }
  }
}

// A photograph of size w × h texels: dead leaves under smooth illumination, with film grain,
// blurred to the softness of a printed photo.
Canvas MakePhotoCanvas(int w, int h, Rng& rng) {
  Canvas photo(w, h, false, Colour::Constant(0.5f));
  const std::vector<Colour> palette = NaturalPalette(rng, rng.UniformInt(4, 6));
  PaintDeadLeaves(photo, palette, rng);
  const TileableNoise noise(rng.NextU64());
  photo.ForEach([&](int x, int y, Colour& c) {
    const float light = 1.0f + 0.18f * Fbm(noise, x, y, w, h, 2, 2, 3);
    const float grain =
        0.02f * Fbm(noise, x, y, w, h, std::max(2, w / 2), std::max(2, h / 2), 1, 0.5f, 1);
    c = c * light + grain;
  });
  photo.Blur(0.8);
  return photo;
}

// Rows of "text": words made of character-sized marks of varying heights, the fine,
// high-contrast texture of print.
void PaintText(Canvas& canvas, Rng& rng, double x0, double y0, double x1, double y1,
               double line_height, const Colour& ink) {
  const double char_w = 0.55 * line_height;
  for (double y = y0; y + line_height <= y1; y += 1.5 * line_height) {
    double x = x0;
    const double line_end = x1 - rng.Uniform(0.0, 0.3) * (x1 - x0);
    while (x < line_end) {
      const int letters = rng.UniformInt(2, 9);
      for (int i = 0; i < letters && x + char_w <= line_end; ++i) {
        const double top = y + line_height * (rng.Bernoulli(0.3) ? 0.0 : 0.3);
        const double bottom = y + line_height * (rng.Bernoulli(0.15) ? 1.15 : 0.9);
        canvas.FillRect(x + 0.1 * char_w, top, x + 0.8 * char_w, bottom, ink, 0.9f);
        x += char_w;
      }
      x += char_w;
    }
  }
}

// Streaks of wood grain along x, as a brightness factor around 1. `phase` shifts the rings
// (a different board or panel).
float WoodGrain(const TileableNoise& noise, double x, double y, int w, int h, int rings_across,
                double phase) {
  const float warp = Fbm(noise, x, y, w, h, 2, 8, 4, 0.5f, 0);
  const float rings = static_cast<float>(
      std::sin(kTwoPi * (y / h * rings_across + 2.5 * static_cast<double>(warp) + phase)));
  const float streaks = Fbm(noise, x, y, w, h, 4, 128, 3, 0.5f, 1);
  const float figure = Fbm(noise, x, y, w, h, 4, 4, 6, 0.5f, 2);
  return 1.0f + 0.09f * rings + 0.12f * streaks + 0.10f * figure;
}

}  // namespace

void TextureResolution::Validate() const {
  Require(texel_m >= 0.0005 && texel_m <= 0.05, "textures.texel_m", "must be in [0.0005, 0.05]");
  Require(detail_texel_m >= 0.0005 && detail_texel_m <= 0.05, "textures.detail_texel_m",
          "must be in [0.0005, 0.05]");
  Require(period_m >= 0.5 && period_m <= 20.0, "textures.period_m", "must be in [0.5, 20]");
  Require(period_m / texel_m <= 4096.0, "textures.texel_m",
          "gives more than 4096 texels per period");
}

Colour Hsv(double h, double s, double v) {
  h = std::fmod(h, 360.0);
  if (h < 0.0) h += 360.0;
  s = std::clamp(s, 0.0, 1.0);
  v = std::clamp(v, 0.0, 1.0);
  const double c = v * s;
  const double hp = h / 60.0;
  const double x = c * (1.0 - std::abs(std::fmod(hp, 2.0) - 1.0));
  double r = 0;
  double g = 0;
  double b = 0;
  if (hp < 1) {
    r = c, g = x;
  } else if (hp < 2) {
    r = x, g = c;
  } else if (hp < 3) {
    g = c, b = x;
  } else if (hp < 4) {
    g = x, b = c;
  } else if (hp < 5) {
    r = x, b = c;
  } else {
    r = c, b = x;
  }
  const double m = v - c;
  return Colour(static_cast<float>(r + m), static_cast<float>(g + m), static_cast<float>(b + m));
}

Texture MakePaintedTexture(const std::string& name, const Colour& base, float unevenness, Rng rng,
                           const TextureResolution& res) {
  Tile tile = MakeTile(res, base);
  const TileableNoise noise(rng.NextU64());
  const int n = tile.canvas.width();
  tile.canvas.ForEach([&](int x, int y, Colour& c) {
    // Mostly metre-scale unevenness (a smoother spectrum than 1/f), and a trace of roller
    // texture at the centimetre scale.
    const float broad = Fbm(noise, x, y, n, n, 2, 2, 4, 0.4f);
    const float fine = Fbm(noise, x, y, n, n, 64, 64, 3, 0.5f, 1);
    c = base * (1.0f + unevenness * (broad + 0.1f * fine));
  });
  return TileTexture(name, tile, res);
}

Texture MakePlasterTexture(const std::string& name, const Colour& base, Rng rng,
                           const TextureResolution& res) {
  Tile tile = MakeTile(res, base);
  const TileableNoise noise(rng.NextU64());
  const int n = tile.canvas.width();
  const Colour stain_tint = Colour(0.93f, 0.88f, 0.80f);
  tile.canvas.ForEach([&](int x, int y, Colour& c) {
    // Rough plaster: a rougher-than-1/f mottling down to the texel, and a trowel speckle.
    const float mottle = Fbm(noise, x, y, n, n, 2, 2, 8, 0.62f);
    const float stain = Smoothstep(0.15f, 0.55f, Fbm(noise, x, y, n, n, 3, 3, 5, 0.5f, 1));
    const float speckle = Fbm(noise, x, y, n, n, 128, 128, 2, 0.5f, 2);
    c = base * (1.0f + 0.14f * mottle + 0.08f * speckle);
    c *= (1.0f - stain) + stain * stain_tint;
  });
  const int scratches = rng.UniformInt(6, 14);
  for (int i = 0; i < scratches; ++i) {
    const double x = rng.Uniform(0, n);
    const double y = rng.Uniform(0, n);
    const double length = rng.Uniform(0.05, 0.3) * tile.texels_per_m;
    const double a = rng.Uniform(0.0, kTwoPi);
    tile.canvas.DrawLine(x, y, x + length * std::cos(a), y + length * std::sin(a),
                         rng.Uniform(0.8, 2.0), base * 0.6f,
                         static_cast<float>(rng.Uniform(0.15, 0.35)));
  }
  return TileTexture(name, tile, res);
}

Texture MakeWallpaperTexture(const std::string& name, Rng rng, const TextureResolution& res) {
  const double hue = rng.Uniform(0.0, 360.0);
  const Colour c1 = Hsv(hue, rng.Uniform(0.15, 0.3), rng.Uniform(0.75, 0.88));
  const Colour c2 = Hsv(hue + 25.0, rng.Uniform(0.25, 0.45), rng.Uniform(0.55, 0.7));
  const Colour accent = Hsv(hue + 180.0, rng.Uniform(0.3, 0.55), rng.Uniform(0.35, 0.55));
  Tile tile = MakeTile(res, c1);
  Canvas& canvas = tile.canvas;
  const int n = canvas.width();
  const int stripes =
      std::max(2, static_cast<int>(std::round(res.period_m / rng.Uniform(0.09, 0.15))));
  const double pitch = static_cast<double>(n) / stripes;
  int rows = std::max(2, static_cast<int>(std::round(n / (1.3 * pitch))));
  rows += rows % 2;  // even, so the half-pitch offset of alternate rows tiles
  const double row_pitch = static_cast<double>(n) / rows;
  for (int s = 0; s < stripes; ++s) {
    const double x0 = s * pitch + 0.62 * pitch;
    canvas.FillRect(x0, 0, x0 + 0.26 * pitch, n, c2);
    canvas.FillRect(x0 - 0.04 * pitch, 0, x0 - 0.01 * pitch, n, accent, 0.7f);
  }
  for (int r = 0; r < rows; ++r) {
    for (int s = 0; s < stripes; ++s) {
      const double cx = (s + 0.3 + (r % 2 == 0 ? 0.0 : 0.5)) * pitch;
      const double cy = (r + 0.5) * row_pitch;
      const double petal = 0.07 * pitch;
      canvas.FillDisc(cx, cy, 0.9 * petal, accent);
      for (int k = 0; k < 4; ++k) {
        const double a = k * 0.5 * std::numbers::pi + 0.25 * std::numbers::pi;
        canvas.FillDisc(cx + 1.8 * petal * std::cos(a), cy + 1.8 * petal * std::sin(a), 0.7 * petal,
                        c2 * 0.85f);
      }
    }
  }
  const TileableNoise noise(rng.NextU64());
  canvas.ForEach([&](int x, int y, Colour& c) {
    c *= 1.0f + 0.06f * Fbm(noise, x, y, n, n, 2, 2, 6) +
         0.025f * Fbm(noise, x, y, n, n, 128, 128, 2, 0.5f, 1);
  });
  return TileTexture(name, tile, res);
}

Texture MakeBrickTexture(const std::string& name, Rng rng, const TextureResolution& res) {
  const Colour mortar = Hsv(35.0, 0.08, rng.Uniform(0.55, 0.68));
  Tile tile = MakeTile(res, mortar);
  Canvas& canvas = tile.canvas;
  const int n = canvas.width();
  const TileableNoise noise(rng.NextU64());
  canvas.ForEach([&](int x, int y, Colour& c) {
    c = mortar * (1.0f + 0.12f * Fbm(noise, x, y, n, n, 64, 64, 3, 0.6f, 3));
  });
  const int cols = std::max(2, static_cast<int>(std::round(res.period_m / 0.225)));
  int rows = std::max(2, static_cast<int>(std::round(res.period_m / 0.075)));
  rows += rows % 2;
  const double bw = static_cast<double>(n) / cols;
  const double bh = static_cast<double>(n) / rows;
  const double joint = 0.01 * tile.texels_per_m;
  const double base_hue = rng.Uniform(8.0, 22.0);
  for (int r = 0; r < rows; ++r) {
    for (int k = 0; k < cols; ++k) {
      const double x0 = k * bw + (r % 2 == 0 ? 0.0 : 0.5 * bw);
      const double y0 = r * bh;
      Colour brick =
          Hsv(base_hue + rng.Uniform(-6.0, 6.0), rng.Uniform(0.4, 0.7), rng.Uniform(0.3, 0.58));
      if (rng.Bernoulli(0.08)) brick *= 0.65f;  // an over-fired brick
      const int layer = 4 + (r * cols + k) % 7;
      canvas.FillRectWith(x0 + 0.5 * joint, y0 + 0.5 * joint, x0 + bw - 0.5 * joint,
                          y0 + bh - 0.5 * joint, [&](double px, double py) {
                            const float v = 1.0f + 0.14f * Fbm(noise, px, py, n, n, 32, 32, 5) +
                                            0.06f * Fbm(noise, px, py, n, n, 8, 8, 3, 0.5f, layer);
                            return (brick * v).eval();
                          });
      // Darker arrises: the brick faces are slightly rounded at their edges.
      canvas.MultiplyRect(x0 + 0.5 * joint, y0 + bh - 0.5 * joint - 1.0, x0 + bw - 0.5 * joint,
                          y0 + bh - 0.5 * joint, 0.8f);
    }
  }
  return TileTexture(name, tile, res);
}

Texture MakeWoodGrainTexture(const std::string& name, const Colour& base, Rng rng,
                             const TextureResolution& res) {
  Tile tile = MakeTile(res, base);
  const TileableNoise noise(rng.NextU64());
  const int n = tile.canvas.width();
  const int rings = static_cast<int>(std::round(res.period_m / 0.007));
  tile.canvas.ForEach(
      [&](int x, int y, Colour& c) { c = base * WoodGrain(noise, x, y, n, n, rings, 0.0); });
  return TileTexture(name, tile, res);
}

Texture MakeWoodPlankTexture(const std::string& name, Rng rng, const TextureResolution& res) {
  Tile tile = MakeTile(res, Colour::Constant(0.3f));
  Canvas& canvas = tile.canvas;
  const int n = canvas.width();
  const TileableNoise noise(rng.NextU64());
  const int rows = std::max(2, static_cast<int>(std::round(res.period_m / 0.16)));
  const double bh = static_cast<double>(n) / rows;
  const int rings = static_cast<int>(std::round(res.period_m / 0.006));
  const double gap = 0.0025 * tile.texels_per_m;
  const double base_hue = rng.Uniform(22.0, 36.0);
  const double base_value = rng.Uniform(0.4, 0.62);
  for (int r = 0; r < rows; ++r) {
    // Joints between boards: a cyclic partition of the row, so the floor tiles.
    const int num_cuts = rng.UniformInt(1, 3);
    std::vector<double> cuts;
    cuts.reserve(static_cast<std::size_t>(num_cuts));
    for (int i = 0; i < num_cuts; ++i) cuts.push_back(rng.Uniform(0.0, n));
    std::sort(cuts.begin(), cuts.end());
    const double y0 = r * bh;
    for (int i = 0; i < num_cuts; ++i) {
      const double x0 = cuts[i];
      const double x1 = i + 1 < num_cuts ? cuts[i + 1] : cuts[0] + n;
      const Colour board = Hsv(base_hue + rng.Uniform(-4.0, 4.0), rng.Uniform(0.45, 0.65),
                               base_value * rng.Uniform(0.75, 1.2));
      const double phase = rng.Uniform(0.0, 1.0);
      canvas.FillRectWith(x0, y0, x1, y0 + bh, [&](double px, double py) {
        return (board * WoodGrain(noise, px, py, n, n, rings, phase)).eval();
      });
      canvas.MultiplyRect(x0 - 0.5 * gap, y0, x0 + 0.5 * gap, y0 + bh, 0.35f);
      if (rng.Bernoulli(0.4)) {  // a knot
        const double kx = rng.Uniform(x0, x1);
        const double ky = rng.Uniform(y0 + 0.2 * bh, y0 + 0.8 * bh);
        canvas.FillDisc(kx, ky, rng.Uniform(0.006, 0.014) * tile.texels_per_m, board * 0.55f, 0.7f);
      }
    }
    canvas.MultiplyRect(0, y0 - 0.5 * gap, n, y0 + 0.5 * gap, 0.35f);
  }
  return TileTexture(name, tile, res);
}

Texture MakeTileTexture(const std::string& name, double tile_m, Rng rng,
                        const TextureResolution& res) {
  const Colour grout = Hsv(40.0, 0.05, rng.Uniform(0.6, 0.75));
  Tile tile = MakeTile(res, grout);
  Canvas& canvas = tile.canvas;
  const int n = canvas.width();
  const TileableNoise noise(rng.NextU64());
  const int count = std::max(1, static_cast<int>(std::round(res.period_m / tile_m)));
  const double size = static_cast<double>(n) / count;
  const double joint = 0.004 * tile.texels_per_m;
  const double hue = rng.Uniform(0.0, 360.0);
  const double sat = rng.Uniform(0.05, 0.3);
  const double value = rng.Uniform(0.5, 0.8);
  for (int j = 0; j < count; ++j) {
    for (int i = 0; i < count; ++i) {
      const Colour base = Hsv(hue + rng.Uniform(-8, 8), sat, value * rng.Uniform(0.9, 1.1));
      const int layer = 1 + (j * count + i) % 5;
      canvas.FillRectWith(
          i * size + 0.5 * joint, j * size + 0.5 * joint, (i + 1) * size - 0.5 * joint,
          (j + 1) * size - 0.5 * joint, [&](double px, double py) {
            const float vein =
                std::exp(-12.0f * std::abs(Fbm(noise, px, py, n, n, 4, 4, 6, 0.6f, layer)));
            const float cloud = Fbm(noise, px, py, n, n, 8, 8, 5, 0.5f, 0);
            return (base * (1.0f - 0.3f * vein + 0.08f * cloud)).eval();
          });
      canvas.MultiplyRect(i * size + 0.5 * joint, (j + 1) * size - 0.5 * joint - 1.0,
                          (i + 1) * size - 0.5 * joint, (j + 1) * size - 0.5 * joint, 0.88f);
    }
  }
  return TileTexture(name, tile, res);
}

Texture MakeCarpetTileTexture(const std::string& name, Rng rng, const TextureResolution& res) {
  Tile tile = MakeTile(res, Colour::Constant(0.3f));
  Canvas& canvas = tile.canvas;
  const int n = canvas.width();
  const TileableNoise noise(rng.NextU64());
  const int count = std::max(1, static_cast<int>(std::round(res.period_m / 0.5)));
  const double size = static_cast<double>(n) / count;
  const double hue = rng.Uniform(190.0, 240.0);
  const Colour main = Hsv(hue, rng.Uniform(0.1, 0.3), rng.Uniform(0.3, 0.45));
  const Colour accent =
      Hsv(hue + rng.Uniform(-30, 30), rng.Uniform(0.2, 0.45), rng.Uniform(0.18, 0.3));
  for (int j = 0; j < count; ++j) {
    for (int i = 0; i < count; ++i) {
      const bool along_x = (i + j) % 2 == 0;
      const Colour base = (rng.Bernoulli(0.2) ? accent : main) * rng.Uniform(0.92, 1.08);
      canvas.FillRectWith(
          i * size, j * size, (i + 1) * size, (j + 1) * size, [&](double px, double py) {
            // Pile stripes along alternating directions: the pattern of the floor.
            const float pile = along_x ? Fbm(noise, px, py, n, n, 4, 192, 3, 0.6f, 1)
                                       : Fbm(noise, px, py, n, n, 192, 4, 3, 0.6f, 2);
            const float fibre = Fbm(noise, px, py, n, n, 256, 256, 1, 0.5f, 3);
            const float wear = Fbm(noise, px, py, n, n, 2, 2, 5);
            return (base * (1.0f + 0.22f * pile + 0.12f * fibre + 0.06f * wear)).eval();
          });
      canvas.MultiplyRect(i * size, j * size, (i + 1) * size, j * size + 1.0, 0.8f);
      canvas.MultiplyRect(i * size, j * size, i * size + 1.0, (j + 1) * size, 0.8f);
    }
  }
  return TileTexture(name, tile, res);
}

Texture MakeCeilingTileTexture(const std::string& name, Rng rng, const TextureResolution& res) {
  const Colour board = Hsv(45.0, 0.04, rng.Uniform(0.78, 0.86));
  Tile tile = MakeTile(res, board);
  Canvas& canvas = tile.canvas;
  const int n = canvas.width();
  const TileableNoise noise(rng.NextU64());
  canvas.ForEach([&](int x, int y, Colour& c) {
    c = board * (1.0f + 0.04f * Fbm(noise, x, y, n, n, 4, 4, 6) +
                 0.05f * Fbm(noise, x, y, n, n, 256, 256, 1, 0.5f, 1));
  });
  // Acoustic fissures: many small dark pits.
  const double area_cm2 = res.period_m * res.period_m * 1e4;
  const int pits = static_cast<int>(0.25 * area_cm2);
  for (int i = 0; i < pits; ++i) {
    canvas.FillDisc(rng.Uniform(0, n), rng.Uniform(0, n),
                    rng.LogUniform(0.4, 1.6) * 0.004 * tile.texels_per_m, board * 0.55f,
                    static_cast<float>(rng.Uniform(0.2, 0.5)));
  }
  const int count = std::max(1, static_cast<int>(std::round(res.period_m / 0.6)));
  const double size = static_cast<double>(n) / count;
  const double bar = 0.024 * tile.texels_per_m;
  const Colour metal = Colour::Constant(0.88f);
  for (int i = 0; i < count; ++i) {
    canvas.FillRect(i * size - 0.5 * bar, 0, i * size + 0.5 * bar, n, metal);
    canvas.FillRect(0, i * size - 0.5 * bar, n, i * size + 0.5 * bar, metal);
    canvas.MultiplyRect(i * size + 0.5 * bar, 0, i * size + 0.5 * bar + 1.5, n, 0.75f);
    canvas.MultiplyRect(0, i * size + 0.5 * bar, n, i * size + 0.5 * bar + 1.5, 0.75f);
  }
  return TileTexture(name, tile, res);
}

Texture MakeFabricTexture(const std::string& name, const Colour& base, Rng rng,
                          const TextureResolution& res) {
  Tile tile = MakeTile(res, base);
  const int n = tile.canvas.width();
  const TileableNoise noise(rng.NextU64());
  const int threads = std::max(2, n / 3);  // a weave of about three texels per thread
  tile.canvas.ForEach([&](int x, int y, Colour& c) {
    const double wx = std::sin(kTwoPi * (x + 0.5) * threads / n);
    const double wy = std::sin(kTwoPi * (y + 0.5) * threads / n);
    const float weave = static_cast<float>(wx * wy);
    const float heather = Fbm(noise, x, y, n, n, 128, 128, 2, 0.5f, 1);
    const float mottle = Fbm(noise, x, y, n, n, 4, 4, 5);
    c = base * (1.0f + 0.07f * weave + 0.1f * heather + 0.07f * mottle);
  });
  return TileTexture(name, tile, res);
}

Texture MakeCardboardTexture(const std::string& name, Rng rng, const TextureResolution& res) {
  const Colour base = Hsv(rng.Uniform(26.0, 34.0), rng.Uniform(0.4, 0.55), rng.Uniform(0.5, 0.62));
  Tile tile = MakeTile(res, base);
  Canvas& canvas = tile.canvas;
  const int n = canvas.width();
  const TileableNoise noise(rng.NextU64());
  const int flutes = static_cast<int>(std::round(res.period_m / 0.008));
  canvas.ForEach([&](int x, int y, Colour& c) {
    const float flute = static_cast<float>(std::sin(kTwoPi * (x + 0.5) * flutes / n));
    c = base * (1.0f + 0.08f * Fbm(noise, x, y, n, n, 4, 4, 7) + 0.025f * flute);
  });
  const double m = tile.texels_per_m;
  // Packing tape across the middle, print marks and labels.
  const double tape_y = rng.Uniform(0.3, 0.7) * n;
  canvas.FillRect(0, tape_y, n, tape_y + 0.05 * m, base * 1.25f, 0.85f);
  canvas.MultiplyRect(0, tape_y, n, tape_y + 1.0, 0.85f);
  const int marks = rng.UniformInt(4, 8);
  for (int i = 0; i < marks; ++i) {
    const double x = rng.Uniform(0, n);
    const double y = rng.Uniform(0, n);
    if (rng.Bernoulli(0.5)) {
      canvas.FillRect(x, y, x + rng.Uniform(0.05, 0.2) * m, y + rng.Uniform(0.03, 0.12) * m,
                      Colour::Constant(0.08f), 0.8f);
    } else {
      PaintText(canvas, rng, x, y, x + rng.Uniform(0.1, 0.3) * m, y + 0.08 * m, 0.012 * m,
                Colour::Constant(0.1f));
    }
  }
  if (rng.Bernoulli(0.6)) {  // a white shipping label
    const double x = rng.Uniform(0, n);
    const double y = rng.Uniform(0, n);
    canvas.FillRect(x, y, x + 0.15 * m, y + 0.1 * m, Colour::Constant(0.9f));
    PaintText(canvas, rng, x + 0.01 * m, y + 0.01 * m, x + 0.14 * m, y + 0.09 * m, 0.01 * m,
              Colour::Constant(0.08f));
  }
  return TileTexture(name, tile, res);
}

Texture MakeSmoothTexture(const std::string& name, const Colour& base, float unevenness, Rng rng,
                          const TextureResolution& res) {
  Tile tile = MakeTile(res, base);
  const int n = tile.canvas.width();
  const TileableNoise noise(rng.NextU64());
  tile.canvas.ForEach([&](int x, int y, Colour& c) {
    const float broad = Fbm(noise, x, y, n, n, 2, 2, 5);
    const float brushed = Fbm(noise, x, y, n, n, 4, 256, 2, 0.5f, 1);
    c = base * (1.0f + unevenness * (broad + 0.5f * brushed));
  });
  return TileTexture(name, tile, res);
}

Texture MakePhotoTexture(const std::string& name, double width_m, double height_m, Rng rng,
                         const TextureResolution& res) {
  Canvas canvas = MakePictureCanvas(width_m, height_m, res, Colour::Constant(0.9f));
  const Canvas photo = MakePhotoCanvas(canvas.width(), canvas.height(), rng);
  Paste(photo, canvas, 0, 0);
  return PictureTexture(name, canvas, width_m, height_m);
}

Texture MakePosterTexture(const std::string& name, double width_m, double height_m, Rng rng,
                          const TextureResolution& res) {
  const Colour paper = Colour(0.9f, 0.89f, 0.86f);
  Canvas canvas = MakePictureCanvas(width_m, height_m, res, paper);
  const int w = canvas.width();
  const int h = canvas.height();
  const double px_per_m_x = w / width_m;
  const double px_per_m_y = h / height_m;
  const double margin_x = 0.04 * w;
  const double margin_y = 0.04 * h;
  const TileableNoise noise(rng.NextU64());
  const int layout = rng.UniformInt(0, 2);
  const Colour ink = Colour::Constant(0.06f);
  const double text_h = 0.012 * px_per_m_y;
  if (layout == 0) {
    // A photograph with a title and text below.
    const int photo_w = static_cast<int>(w - 2 * margin_x);
    const int photo_h = static_cast<int>(0.62 * h);
    Paste(MakePhotoCanvas(photo_w, photo_h, rng), canvas, static_cast<int>(margin_x),
          static_cast<int>(margin_y));
    const double title_y = margin_y + photo_h + 0.03 * h;
    PaintText(canvas, rng, margin_x, title_y, w - margin_x, title_y + 0.06 * h, 0.04 * h, ink);
    PaintText(canvas, rng, margin_x, title_y + 0.09 * h, w - margin_x, h - margin_y, text_h, ink);
  } else if (layout == 1) {
    // Colour blocks between black bars, split recursively.
    const std::vector<Colour> palette = {Hsv(rng.Uniform(0, 60), 0.8, 0.75),
                                         Hsv(rng.Uniform(190, 240), 0.75, 0.55),
                                         Hsv(rng.Uniform(45, 60), 0.8, 0.85), paper, paper};
    struct Box {
      double x0, y0, x1, y1;
      int depth;
    };
    std::vector<Box> stack = {{margin_x, margin_y, w - margin_x, h - margin_y, 0}};
    const double bar = 0.012 * px_per_m_x;
    while (!stack.empty()) {
      const Box b = stack.back();
      stack.pop_back();
      const bool split = b.depth < 2 || (b.depth < 5 && rng.Bernoulli(0.6));
      const double bw = b.x1 - b.x0;
      const double bh = b.y1 - b.y0;
      if (split && std::max(bw, bh) > 8 * bar) {
        const double t = rng.Uniform(0.3, 0.7);
        if (bw > bh) {
          stack.push_back({b.x0, b.y0, b.x0 + t * bw, b.y1, b.depth + 1});
          stack.push_back({b.x0 + t * bw, b.y0, b.x1, b.y1, b.depth + 1});
        } else {
          stack.push_back({b.x0, b.y0, b.x1, b.y0 + t * bh, b.depth + 1});
          stack.push_back({b.x0, b.y0 + t * bh, b.x1, b.y1, b.depth + 1});
        }
        continue;
      }
      canvas.FillRect(b.x0, b.y0, b.x1, b.y1, ink);
      canvas.FillRect(b.x0 + 0.5 * bar, b.y0 + 0.5 * bar, b.x1 - 0.5 * bar, b.y1 - 0.5 * bar,
                      palette[static_cast<std::size_t>(rng.UniformInt(0, 4))]);
    }
  } else {
    // Geometric shapes on a coloured ground, with a headline.
    const Colour ground = Hsv(rng.Uniform(0, 360), rng.Uniform(0.3, 0.7), rng.Uniform(0.3, 0.8));
    canvas.FillRect(margin_x, margin_y, w - margin_x, h - margin_y, ground);
    const int shapes = rng.UniformInt(6, 16);
    for (int i = 0; i < shapes; ++i) {
      const Colour c = Hsv(rng.Uniform(0, 360), rng.Uniform(0.2, 0.9), rng.Uniform(0.1, 0.95));
      const double r = rng.LogUniform(0.02, 0.25) * w;
      const double cx = rng.Uniform(margin_x + r, w - margin_x - r);
      const double cy = rng.Uniform(margin_y + r, 0.75 * h - r);
      if (rng.Bernoulli(0.5)) {
        canvas.FillDisc(cx, cy, r, c);
        canvas.FillDisc(cx, cy, 0.6 * r, ground, rng.Bernoulli(0.4) ? 1.0f : 0.0f);
      } else {
        canvas.FillRect(cx - r, cy - 0.6 * r, cx + r, cy + 0.6 * r, c);
      }
    }
    PaintText(canvas, rng, margin_x * 2, 0.8 * h, w - 2 * margin_x, 0.86 * h, 0.045 * h,
              Colour::Constant(0.95f));
    PaintText(canvas, rng, margin_x * 2, 0.88 * h, w - 2 * margin_x, h - 1.5 * margin_y, text_h,
              Colour::Constant(0.9f));
  }
  // Paper texture and a little uneven light.
  canvas.ForEach([&](int x, int y, Colour& c) {
    c *= 1.0f + 0.04f * Fbm(noise, x, y, w, h, 2, 2, 4) +
         0.02f * Fbm(noise, x, y, w, h, std::max(2, w / 4), std::max(2, h / 4), 1, 0.5f, 1);
  });
  canvas.Blur(0.5);
  return PictureTexture(name, canvas, width_m, height_m);
}

Texture MakeBookRowTexture(const std::string& name, double width_m, double height_m, Rng rng,
                           const TextureResolution& res) {
  Canvas canvas = MakePictureCanvas(width_m, height_m, res, Colour::Constant(0.05f));
  const int w = canvas.width();
  const int h = canvas.height();
  const double sx = w / width_m;
  const double sy = h / height_m;
  double x = rng.Uniform(0.0, 0.01) * sx;
  while (x < w) {
    const double bw = rng.Uniform(0.015, 0.05) * sx;
    if (rng.Bernoulli(0.06)) {  // a gap in the row
      x += rng.Uniform(0.01, 0.04) * sx;
      continue;
    }
    const double top = h * (1.0 - rng.Uniform(0.62, 0.97));
    const Colour cover = Hsv(rng.Uniform(0, 360), rng.Uniform(0.2, 0.85), rng.Uniform(0.15, 0.8));
    const double x1 = std::min<double>(w, x + bw);
    canvas.FillRect(x, top, x1, h, cover);
    // Bands and a title running down the spine.
    const int bands = rng.UniformInt(0, 3);
    const Colour band = rng.Bernoulli(0.5) ? Colour(0.85f, 0.75f, 0.4f) : cover * 0.4f;
    for (int i = 0; i < bands; ++i) {
      const double by = rng.Uniform(top, h - 0.01 * sy);
      canvas.FillRect(x, by, x1, by + rng.Uniform(0.003, 0.012) * sy, band);
    }
    const Colour title = cover.mean() > 0.45f ? Colour::Constant(0.08f) : Colour(0.9f, 0.85f, 0.7f);
    const double ty0 = top + 0.15 * (h - top);
    const double ty1 = top + rng.Uniform(0.5, 0.8) * (h - top);
    for (double ty = ty0; ty < ty1; ty += 0.009 * sy) {
      if (rng.Bernoulli(0.25)) continue;
      canvas.FillRect(x + 0.35 * bw, ty, x + 0.65 * bw, ty + 0.006 * sy, title, 0.9f);
    }
    // Rounded spines: darker towards their sides.
    canvas.MultiplyRect(x, top, x + 0.12 * bw, h, 0.7f);
    canvas.MultiplyRect(x1 - 0.12 * bw, top, x1, h, 0.75f);
    x += bw;
  }
  canvas.Blur(0.5);
  return PictureTexture(name, canvas, width_m, height_m);
}

Texture MakeScreenTexture(const std::string& name, double width_m, double height_m, Rng rng,
                          const TextureResolution& res) {
  Canvas canvas = MakePictureCanvas(width_m, height_m, res, Colour::Constant(0.2f));
  const int w = canvas.width();
  const int h = canvas.height();
  Canvas wallpaper = MakePhotoCanvas(w, h, rng);
  wallpaper.Blur(2.0);
  Paste(wallpaper, canvas, 0, 0);
  const int windows = rng.UniformInt(1, 3);
  for (int i = 0; i < windows; ++i) {
    const double x0 = rng.Uniform(0.02, 0.4) * w;
    const double y0 = rng.Uniform(0.02, 0.35) * h;
    const double x1 = std::min(w - 2.0, x0 + rng.Uniform(0.35, 0.6) * w);
    const double y1 = std::min(0.9 * h, y0 + rng.Uniform(0.35, 0.6) * h);
    canvas.FillRect(x0 + 2, y0 + 2, x1 + 2, y1 + 2, Colour::Constant(0.0f), 0.4f);  // shadow
    canvas.FillRect(x0, y0, x1, y1, Colour::Constant(0.93f));
    canvas.FillRect(x0, y0, x1, y0 + 0.06 * h, Hsv(rng.Uniform(190, 230), 0.5, 0.6));
    PaintText(canvas, rng, x0 + 0.03 * w, y0 + 0.1 * h, x1 - 0.03 * w, y1 - 0.03 * h, 0.025 * h,
              Colour::Constant(0.12f));
  }
  canvas.FillRect(0, 0.93 * h, w, h, Colour::Constant(0.12f));
  for (int i = 0; i < 8; ++i) {
    const double x = (0.02 + 0.05 * i) * w;
    canvas.FillRect(x, 0.945 * h, x + 0.035 * w, 0.985 * h, Hsv(rng.Uniform(0, 360), 0.6, 0.8));
  }
  return PictureTexture(name, canvas, width_m, height_m);
}

Texture MakeWhiteboardTexture(const std::string& name, double width_m, double height_m, Rng rng,
                              const TextureResolution& res) {
  const Colour white = Colour::Constant(0.9f);
  Canvas canvas = MakePictureCanvas(width_m, height_m, res, white);
  const int w = canvas.width();
  const int h = canvas.height();
  const TileableNoise noise(rng.NextU64());
  canvas.ForEach([&](int x, int y, Colour& c) {
    // Smudges of wiped-off marker.
    const float smudge = Smoothstep(0.1f, 0.6f, Fbm(noise, x, y, w, h, 3, 3, 6, 0.55f));
    c = white * (1.0f - 0.05f * smudge);
  });
  const std::vector<Colour> markers = {Colour(0.1f, 0.15f, 0.5f), Colour(0.08f, 0.08f, 0.08f),
                                       Colour(0.6f, 0.08f, 0.08f), Colour(0.1f, 0.4f, 0.15f)};
  const double sy = h / height_m;
  const double sx = w / width_m;
  const double letter = 0.035 * sy;
  const double stroke = std::max(1.2, 0.004 * sy);
  double y = 0.08 * h;
  while (y < 0.85 * h) {
    const Colour& ink = markers[static_cast<std::size_t>(rng.UniformInt(0, 3))];
    double x = rng.Uniform(0.05, 0.3) * w;
    const double end = rng.Uniform(0.5, 0.95) * w;
    while (x < end) {
      // Handwriting: a few random strokes per letter.
      double px = x;
      double py = y + rng.Uniform(0.2, 0.8) * letter;
      const int strokes = rng.UniformInt(2, 4);
      for (int s = 0; s < strokes; ++s) {
        const double nx = x + rng.Uniform(0.0, 0.7) * letter;
        const double ny = y + rng.Uniform(0.0, 1.0) * letter;
        canvas.DrawLine(px, py, nx, ny, stroke, ink, 0.9f);
        px = nx;
        py = ny;
      }
      x += rng.Bernoulli(0.2) ? 1.4 * letter : 0.75 * letter;
    }
    y += rng.Uniform(1.5, 2.5) * letter;
  }
  // A diagram: a box and an arrow.
  const double bx = rng.Uniform(0.55, 0.75) * w;
  const double by = rng.Uniform(0.5, 0.7) * h;
  const double bs = 0.12 * sx;
  const Colour& ink = markers[0];
  canvas.DrawLine(bx, by, bx + bs, by, stroke, ink);
  canvas.DrawLine(bx + bs, by, bx + bs, by + 0.7 * bs, stroke, ink);
  canvas.DrawLine(bx + bs, by + 0.7 * bs, bx, by + 0.7 * bs, stroke, ink);
  canvas.DrawLine(bx, by + 0.7 * bs, bx, by, stroke, ink);
  canvas.DrawLine(bx - 0.3 * w * 0.3, by - 0.1 * h, bx, by + 0.3 * bs, stroke, ink);
  return PictureTexture(name, canvas, width_m, height_m);
}

Texture MakeDoorTexture(const std::string& name, double width_m, double height_m, Rng rng,
                        const TextureResolution& res) {
  const bool painted = rng.Bernoulli(0.5);
  const Colour base =
      painted ? Hsv(rng.Uniform(0, 360), rng.Uniform(0.0, 0.15), 0.85)
              : Hsv(rng.Uniform(22, 34), rng.Uniform(0.45, 0.65), rng.Uniform(0.35, 0.55));
  Canvas canvas = MakePictureCanvas(width_m, height_m, res, base);
  const int w = canvas.width();
  const int h = canvas.height();
  const TileableNoise noise(rng.NextU64());
  const int rings = static_cast<int>(std::round(width_m / 0.006));
  canvas.ForEach([&](int x, int y, Colour& c) {
    // Vertical grain on a wooden door; a faint unevenness on a painted one.
    c = painted ? base * (1.0f + 0.02f * Fbm(noise, x, y, w, h, 2, 4, 5))
                : base * WoodGrain(noise, y, x, h, w, rings, 0.0);
  });
  const double sx = w / width_m;
  const double sy = h / height_m;
  const double rail = 0.12;
  const int rows = rng.UniformInt(2, 3);
  const double panel_h = (height_m - (rows + 1) * rail) / rows;
  const double panel_w = (width_m - 3 * rail) / 2;
  for (int r = 0; r < rows; ++r) {
    for (int col = 0; col < 2; ++col) {
      const double x0 = (rail + col * (panel_w + rail)) * sx;
      const double y0 = (rail + r * (panel_h + rail)) * sy;
      const double x1 = x0 + panel_w * sx;
      const double y1 = y0 + panel_h * sy;
      const double bevel = 0.015 * sx;
      canvas.MultiplyRect(x0, y0, x1, y0 + bevel, 0.7f);           // upper bevel: in shadow
      canvas.MultiplyRect(x0, y0 + bevel, x0 + bevel, y1, 0.8f);   // left bevel
      canvas.MultiplyRect(x1 - bevel, y0 + bevel, x1, y1, 1.1f);   // right bevel: lit
      canvas.MultiplyRect(x0 + bevel, y1 - bevel, x1, y1, 1.12f);  // lower bevel: lit
    }
  }
  return PictureTexture(name, canvas, width_m, height_m);
}

Texture MakeRugTexture(const std::string& name, double width_m, double height_m, Rng rng,
                       const TextureResolution& res) {
  const double hue = rng.Bernoulli(0.5) ? rng.Uniform(350, 370) : rng.Uniform(200, 230);
  const Colour field = Hsv(hue, rng.Uniform(0.5, 0.75), rng.Uniform(0.3, 0.45));
  const Colour border =
      Hsv(hue + 180 + rng.Uniform(-20, 20), rng.Uniform(0.3, 0.6), rng.Uniform(0.5, 0.7));
  const Colour cream = Hsv(45, 0.2, 0.82);
  Canvas canvas = MakePictureCanvas(width_m, height_m, res, field);
  const int w = canvas.width();
  const int h = canvas.height();
  const double sx = w / width_m;
  const double sy = h / height_m;
  auto frame = [&](double inset_m, double width_band_m, const Colour& c) {
    const double ix = inset_m * sx;
    const double iy = inset_m * sy;
    const double bx = width_band_m * sx;
    const double by = width_band_m * sy;
    canvas.FillRect(ix, iy, w - ix, iy + by, c);
    canvas.FillRect(ix, h - iy - by, w - ix, h - iy, c);
    canvas.FillRect(ix, iy, ix + bx, h - iy, c);
    canvas.FillRect(w - ix - bx, iy, w - ix, h - iy, c);
  };
  frame(0.0, 0.12, border);
  frame(0.04, 0.015, cream);
  frame(0.14, 0.02, cream);
  // Medallions on a lattice in the field.
  const double pitch = rng.Uniform(0.18, 0.3);
  for (double cy = 0.25 + 0.5 * pitch; cy < height_m - 0.25; cy += pitch) {
    for (double cx = 0.25 + 0.5 * pitch; cx < width_m - 0.25; cx += pitch) {
      const double r = 0.3 * pitch;
      canvas.FillDisc(cx * sx, cy * sy, r * sx, border);
      canvas.FillDisc(cx * sx, cy * sy, 0.6 * r * sx, cream);
      canvas.FillDisc(cx * sx, cy * sy, 0.25 * r * sx, field * 0.6f);
      for (int k = 0; k < 4; ++k) {
        const double a = k * 0.5 * std::numbers::pi;
        canvas.FillDisc((cx + 1.35 * r * std::cos(a)) * sx, (cy + 1.35 * r * std::sin(a)) * sy,
                        0.22 * r * sx, cream);
      }
    }
  }
  const TileableNoise noise(rng.NextU64());
  canvas.ForEach([&](int x, int y, Colour& c) {
    const float pile = Fbm(noise, x, y, w, h, std::max(2, w / 3), std::max(2, h / 3), 2, 0.5f);
    const float wear = Fbm(noise, x, y, w, h, 3, 3, 5, 0.5f, 1);
    c *= 1.0f + 0.12f * pile + 0.08f * wear;
  });
  canvas.Blur(0.7);
  return PictureTexture(name, canvas, width_m, height_m);
}

Texture MakeLightPanelTexture(const std::string& name, double width_m, double height_m, Rng rng,
                              const TextureResolution& res) {
  Canvas canvas = MakePictureCanvas(width_m, height_m, res, Colour::Constant(0.97f));
  const int w = canvas.width();
  const int h = canvas.height();
  const TileableNoise noise(rng.NextU64());
  const double cells_x = width_m / 0.012;
  const double cells_y = height_m / 0.012;
  canvas.ForEach([&](int x, int y, Colour& c) {
    // A prismatic diffuser: a faint fine grid, brighter towards the middle.
    const double gx = std::cos(kTwoPi * (x + 0.5) / w * cells_x);
    const double gy = std::cos(kTwoPi * (y + 0.5) / h * cells_y);
    const double ex = 2.0 * (x + 0.5) / w - 1.0;
    const double ey = 2.0 * (y + 0.5) / h - 1.0;
    const float falloff = static_cast<float>(1.0 - 0.06 * (ex * ex * ex * ex + ey * ey * ey * ey));
    c = Colour(0.98f, 0.97f, 0.94f) * (falloff * (1.0f + 0.015f * static_cast<float>(gx * gy) +
                                                  0.01f * Fbm(noise, x, y, w, h, 2, 2, 3)));
  });
  return PictureTexture(name, canvas, width_m, height_m);
}

Texture MakeWindowViewTexture(const std::string& name, double width_m, double height_m, Rng rng,
                              const TextureResolution& res) {
  Canvas canvas = MakePictureCanvas(width_m, height_m, res, Colour::Constant(0.8f));
  const int w = canvas.width();
  const int h = canvas.height();
  const TileableNoise noise(rng.NextU64());
  const Colour zenith(0.45f, 0.62f, 0.92f);
  const Colour horizon(0.85f, 0.9f, 0.95f);
  canvas.ForEach([&](int x, int y, Colour& c) {
    const float t = static_cast<float>(y) / h;
    const float cloud = Smoothstep(0.05f, 0.5f, Fbm(noise, x, y, w, h, 3, 2, 6, 0.55f));
    c = zenith + t * (horizon - zenith);
    c += cloud * (Colour::Constant(0.97f) - c);
  });
  // Buildings and trees: dead leaves in the lower part.
  const int land_h = static_cast<int>(0.45 * h);
  Canvas land(w, land_h, false, Colour::Constant(0.3f));
  std::vector<Colour> palette = {Hsv(100, 0.5, 0.35), Hsv(80, 0.4, 0.45), Hsv(30, 0.3, 0.5),
                                 Hsv(0, 0.0, 0.7), Hsv(20, 0.5, 0.4)};
  PaintDeadLeaves(land, palette, rng);
  land.Blur(0.6);
  Paste(land, canvas, 0, h - land_h);
  // Mullions.
  const Colour frame = Colour::Constant(0.92f);
  canvas.FillRect(0.48 * w, 0, 0.52 * w, h, frame);
  canvas.FillRect(0, 0.48 * h, w, 0.52 * h, frame);
  return PictureTexture(name, canvas, width_m, height_m);
}

}  // namespace mgso::synth
