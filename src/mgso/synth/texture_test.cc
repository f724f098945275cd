#include "mgso/synth/texture.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/geometry/types.h"
#include "mgso/synth/noise.h"
#include "mgso/synth/texture_generators.h"

namespace mgso::synth {
namespace {

TEST(Noise, FractalNoiseTilesAndHasTheDocumentedSpread) {
  const TileableNoise noise(5);
  FractalNoiseParams params;
  params.cells_x = 3;
  params.cells_y = 5;
  double sum = 0.0;
  double sum2 = 0.0;
  const int n = 200;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double fx = (i + 0.37) / n;
      const double fy = (j + 0.61) / n;
      const float v = FractalNoise(noise, fx, fy, params);
      EXPECT_FLOAT_EQ(v, FractalNoise(noise, fx + 1.0, fy - 2.0, params));
      const auto vd = static_cast<double>(v);
      sum += vd;
      sum2 += vd * vd;
    }
  }
  const double mean = sum / (n * n);
  const double sigma = std::sqrt(sum2 / (n * n) - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.05);
  EXPECT_NEAR(sigma, 1.0 / 3.0, 0.08);
}

ImageRgbF Checker(int n) {
  ImageRgbF image(n, n);
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      for (int c = 0; c < 3; ++c) image(x, y, c) = ((x + y) % 2 == 0) ? 1.0f : 0.0f;
    }
  }
  return image;
}

TEST(Texture, MipChainAveragesAndTexelCentresAreExact) {
  ImageRgbF image(8, 4);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 8; ++x) {
      for (int c = 0; c < 3; ++c) image(x, y, c) = 0.1f * x + 0.01f * y + 0.001f * c;
    }
  }
  const Texture texture("ramp", image, 0.8, 0.4, /*wrap=*/false);
  EXPECT_EQ(texture.num_levels(), 4);  // 8×4, 4×2, 2×1, 1×1
  // Texel (i, j) has its centre at ((i + 0.5) texel, (j + 0.5) texel) = (0.1 i + 0.05, ...).
  const Eigen::Array3f t = texture.SampleLevel(0.1 * 3 + 0.05, 0.1 * 2 + 0.05, 0);
  EXPECT_NEAR(t[0], 0.1f * 3 + 0.01f * 2, 1e-6);
  EXPECT_NEAR(t[2], 0.1f * 3 + 0.01f * 2 + 0.002f, 1e-6);
  // The coarsest level is the mean.
  double mean = 0.0;
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 8; ++x) mean += static_cast<double>(image(x, y, 0));
  }
  EXPECT_NEAR(texture.LevelImage(3)(0, 0, 0), mean / 32.0, 1e-6);
}

TEST(Texture, LevelOfDetailFollowsTheFootprint) {
  const Texture texture("checker", Checker(64), 0.64, 0.64, true);  // 1 cm texels
  EXPECT_FLOAT_EQ(texture.LevelOfDetail(Vec2d(0.01, 0), Vec2d(0, 0.01)), 0.0f);
  EXPECT_NEAR(texture.LevelOfDetail(Vec2d(0.04, 0), Vec2d(0, 0.04)), 2.0f, 1e-6);
  // Elongated footprints follow the major axis up to the anisotropy limit.
  EXPECT_NEAR(texture.LevelOfDetail(Vec2d(0.16, 0), Vec2d(0, 0.01)),
              std::log2(0.16 / 0.01 / static_cast<double>(Texture::kMaxAnisotropy)), 1e-6);
  // A checkerboard filtered over 4 texels is grey: the mip chain removes what would alias.
  const Eigen::Array3f grey = texture.Sample(0.123, 0.456, 2.0f);
  EXPECT_NEAR(grey[0], 0.5f, 1e-5);
}

TEST(Texture, WrappingTexturesTile) {
  const Texture texture("checker", Checker(16), 0.16, 0.16, true);
  for (const float lod : {0.0f, 0.5f, 1.7f}) {
    const Eigen::Array3f a = texture.Sample(0.0123, 0.0456, lod);
    const Eigen::Array3f b = texture.Sample(0.0123 + 0.16 * 3, 0.0456 - 0.16 * 7, lod);
    EXPECT_TRUE(a.isApprox(b, 1e-5f)) << lod;
  }
}

// Gradient energy of a texture's luminance at mip level `level`, per texel of that level.
double GradientRms(const Texture& texture, int level) {
  const ImageRgbF image = texture.LevelImage(level);
  double sum = 0.0;
  int count = 0;
  for (int y = 0; y + 1 < image.height(); ++y) {
    for (int x = 0; x + 1 < image.width(); ++x) {
      auto lum = [&](int xx, int yy) {
        return 0.3 * static_cast<double>(image(xx, yy, 0)) +
               0.59 * static_cast<double>(image(xx, yy, 1)) +
               0.11 * static_cast<double>(image(xx, yy, 2));
      };
      const double gx = lum(x + 1, y) - lum(x, y);
      const double gy = lum(x, y + 1) - lum(x, y);
      sum += gx * gx + gy * gy;
      ++count;
    }
  }
  return std::sqrt(sum / count);
}

TextureResolution SmallResolution() {
  TextureResolution res;
  res.texel_m = 0.008;
  res.detail_texel_m = 0.005;
  return res;
}

// Natural images have texture at every scale: the gradient energy of a 1/f image stays of the
// same order from fine to coarse levels (a white-noise texture would lose it with every
// level, a smooth one would have none at the fine ones).
TEST(Texture, TexturedSurfacesHaveGradientsAtEveryScale) {
  const TextureResolution res = SmallResolution();
  const std::vector<Texture> textures = {
      MakePlasterTexture("plaster", Colour(0.8f, 0.78f, 0.75f), Rng(1), res),
      MakeBrickTexture("bricks", Rng(2), res),
      MakeWoodPlankTexture("planks", Rng(3), res),
      MakeCarpetTileTexture("carpet", Rng(4), res),
      MakePhotoTexture("photo", 0.6, 0.6, Rng(5), res),
      MakePosterTexture("poster", 0.5, 0.7, Rng(6), res),
      MakeBookRowTexture("books", 0.8, 0.3, Rng(7), res)};
  for (const Texture& texture : textures) {
    for (int level = 0; level <= 4; ++level) {
      EXPECT_GT(GradientRms(texture, level), 0.006) << texture.name() << " level " << level;
    }
  }
}

TEST(Texture, PaintedSurfacesAreNearlyFlat) {
  const Texture paint =
      MakePaintedTexture("paint", Colour(0.8f, 0.8f, 0.78f), 0.025f, Rng(1), SmallResolution());
  // Well below one 8-bit level per texel: no gradient a pixel selector would accept.
  EXPECT_LT(GradientRms(paint, 0), 0.6 / 255.0);
  EXPECT_LT(GradientRms(paint, 0),
            0.15 * GradientRms(MakePlasterTexture("plaster", Colour(0.8f, 0.8f, 0.78f), Rng(1),
                                                  SmallResolution()),
                               0));
}

TEST(Texture, GeneratorsAreDeterministicPerSeed) {
  const TextureResolution res = SmallResolution();
  const ImageRgbF a = MakeWoodPlankTexture("a", Rng(11), res).LevelImage(0);
  const ImageRgbF b = MakeWoodPlankTexture("b", Rng(11), res).LevelImage(0);
  const ImageRgbF c = MakeWoodPlankTexture("c", Rng(12), res).LevelImage(0);
  ASSERT_TRUE(a.SameSize(b));
  bool same = true;
  bool differs = false;
  for (std::size_t i = 0; i < a.num_values(); ++i) {
    same = same && a.data()[i] == b.data()[i];
    differs = differs || a.data()[i] != c.data()[i];
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace mgso::synth
