#include "mgso/synth/scene_bake.h"

#include <algorithm>
#include <cstdint>

#include "mgso/synth/byte_stream.h"

namespace mgso::synth {
namespace {

constexpr std::uint32_t kBakeMagic = 0x4b42474dU;  // "MGBK"

bool IsPowerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

}  // namespace

std::string WriteSceneBake(const Scene& scene) {
  ByteWriter out;
  out.Value(kBakeMagic);
  out.Value<std::uint64_t>(scene.textures().size());
  for (const Texture& texture : scene.textures()) {
    out.String(texture.name());
    out.Value(texture.width_m());
    out.Value(texture.height_m());
    out.Value(texture.wrap());
    const ImageRgbF level0 = texture.LevelImage(0);
    out.Value(level0.width());
    out.Value(level0.height());
    out.Array(level0.data(), level0.num_values());
  }
  out.Value<std::uint64_t>(scene.lightmaps().size());
  for (const Lightmap& map : scene.lightmaps()) map.Write(out);
  return out.Take();
}

bool ReadSceneBake(const std::string& bytes, std::vector<Texture>* textures,
                   std::vector<Lightmap>* lightmaps) {
  ByteReader in(bytes);
  std::uint32_t magic = 0;
  std::uint64_t count = 0;
  if (!in.Value(&magic) || magic != kBakeMagic || !in.Value(&count)) return false;
  textures->clear();
  for (std::uint64_t i = 0; i < count; ++i) {
    std::string name;
    double width_m = 0.0;
    double height_m = 0.0;
    bool wrap = false;
    int width = 0;
    int height = 0;
    std::vector<float> values;
    if (!in.Array(&name) || !in.Value(&width_m) || !in.Value(&height_m) || !in.Value(&wrap) ||
        !in.Value(&width) || !in.Value(&height) || !in.Array(&values)) {
      return false;
    }
    if (!IsPowerOfTwo(width) || !IsPowerOfTwo(height) || !(width_m > 0.0) || !(height_m > 0.0) ||
        values.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3) {
      return false;
    }
    ImageRgbF image(width, height);
    std::copy(values.begin(), values.end(), image.data());
    textures->emplace_back(std::move(name), image, width_m, height_m, wrap);
  }
  if (!in.Value(&count)) return false;
  lightmaps->assign(count, Lightmap());
  for (Lightmap& map : *lightmaps) {
    if (!Lightmap::Read(in, &map)) return false;
  }
  return in.at_end();
}

}  // namespace mgso::synth
