#pragma once
// Procedural textures for the synthetic scenes, generated deterministically from an Rng.
//
// Each generator paints a kind of real surface with natural image statistics: a 1/f
// multi-scale noise base, edges and shapes at several scales (planks, bricks, tiles, book
// spines, "dead leaves" photographs), colour variation, and, for painted walls and plain desk
// tops, large regions with almost no gradient. Repeating surfaces (walls, floors, wood) are
// tileable textures with a period of about 2 m; objects with a picture (posters, books,
// screens, rugs, doors) get a clamped texture sized to the object.
//
// Reflectances are in [0, 1] (about 0.04 for black paper to 0.9 for white paint).

#include <string>

#include <Eigen/Core>

#include "mgso/synth/random.h"
#include "mgso/synth/texture.h"

namespace mgso::synth {

using Colour = Eigen::Array3f;

struct TextureResolution {
  // Texel size of tileable textures (walls, floors, wood).
  double texel_m = 0.004;
  // Texel size of pictures on objects (posters, book spines, screens), which the camera
  // often sees from closer.
  double detail_texel_m = 0.0025;
  // Period of tileable textures.
  double period_m = 2.048;

  template <typename V>
  void VisitFields(V&& v) {
    v("texel_m", texel_m);
    v("detail_texel_m", detail_texel_m);
    v("period_m", period_m);
  }
  void Validate() const;
};

// HSV (h in degrees, s and v in [0, 1]) to RGB.
Colour Hsv(double h, double s, double v);

// --- Tileable surfaces ------------------------------------------------------------------
// Paint with only a faint large-scale unevenness (relative amplitude ~`unevenness`): the
// flat low-texture walls and ceilings where direct odometry finds no gradient.
Texture MakePaintedTexture(const std::string& name, const Colour& base, float unevenness, Rng rng,
                           const TextureResolution& res);
// Rough plaster with multi-scale mottling, stains and a few scratches.
Texture MakePlasterTexture(const std::string& name, const Colour& base, Rng rng,
                           const TextureResolution& res);
// Striped wallpaper with a printed motif.
Texture MakeWallpaperTexture(const std::string& name, Rng rng, const TextureResolution& res);
// Running-bond bricks (~21.5 × 6.5 cm) with mortar joints.
Texture MakeBrickTexture(const std::string& name, Rng rng, const TextureResolution& res);
// Floor boards (~16 cm wide) along u, with grain, staggered joints and gaps.
Texture MakeWoodPlankTexture(const std::string& name, Rng rng, const TextureResolution& res);
// Wood grain along u (furniture), around the given colour.
Texture MakeWoodGrainTexture(const std::string& name, const Colour& base, Rng rng,
                             const TextureResolution& res);
// Square tiles with grout and marbled veins.
Texture MakeTileTexture(const std::string& name, double tile_m, Rng rng,
                        const TextureResolution& res);
// Carpet tiles (50 cm) laid with alternating pile direction: a patterned office floor.
Texture MakeCarpetTileTexture(const std::string& name, Rng rng, const TextureResolution& res);
// Suspended-ceiling tiles (60 cm grid) with speckled acoustic surface.
Texture MakeCeilingTileTexture(const std::string& name, Rng rng, const TextureResolution& res);
// Woven fabric around the given colour.
Texture MakeFabricTexture(const std::string& name, const Colour& base, Rng rng,
                          const TextureResolution& res);
// Cardboard with corrugation, print marks and tape.
Texture MakeCardboardTexture(const std::string& name, Rng rng, const TextureResolution& res);
// Metal, plastic or laminate: the colour with a faint brushed unevenness.
Texture MakeSmoothTexture(const std::string& name, const Colour& base, float unevenness, Rng rng,
                          const TextureResolution& res);

// --- Pictures sized to an object (clamped) ----------------------------------------------
// A photograph: "dead leaves" (occluding discs and rectangles with a power-law size
// distribution, which reproduces the scale invariance and edge statistics of natural
// images; Lee, Mumford and Huang 2001) under smooth illumination, slightly blurred.
Texture MakePhotoTexture(const std::string& name, double width_m, double height_m, Rng rng,
                         const TextureResolution& res);
// A poster: colour blocks, a photograph and lines of "text" on a paper margin.
Texture MakePosterTexture(const std::string& name, double width_m, double height_m, Rng rng,
                          const TextureResolution& res);
// A row of book spines, standing in a dark shelf.
Texture MakeBookRowTexture(const std::string& name, double width_m, double height_m, Rng rng,
                           const TextureResolution& res);
// A computer screen: wallpaper, windows with text and a task bar.
Texture MakeScreenTexture(const std::string& name, double width_m, double height_m, Rng rng,
                          const TextureResolution& res);
// A whiteboard with smudges and marker writing.
Texture MakeWhiteboardTexture(const std::string& name, double width_m, double height_m, Rng rng,
                              const TextureResolution& res);
// A wooden panel door.
Texture MakeDoorTexture(const std::string& name, double width_m, double height_m, Rng rng,
                        const TextureResolution& res);
// A rug with borders and a repeated medallion pattern.
Texture MakeRugTexture(const std::string& name, double width_m, double height_m, Rng rng,
                       const TextureResolution& res);
// The diffuser of a ceiling light panel (emissive: a near-white with faint structure).
Texture MakeLightPanelTexture(const std::string& name, double width_m, double height_m, Rng rng,
                              const TextureResolution& res);
// The view through a window: sky and a dead-leaves landscape (emissive).
Texture MakeWindowViewTexture(const std::string& name, double width_m, double height_m, Rng rng,
                              const TextureResolution& res);

}  // namespace mgso::synth
