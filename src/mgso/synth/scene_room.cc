// The "room" scene: a furnished living room with texture on every surface.

#include <cmath>
#include <numbers>
#include <string>

#include "mgso/synth/furniture.h"
#include "mgso/synth/scene_builder.h"
#include "mgso/synth/scene_library.h"

namespace mgso::synth {
namespace {

// Room interior: x in [-3, 3], y in [-2.5, 2.5], z in [0, 2.8].
constexpr double kWidth = 6.0;
constexpr double kDepth = 5.0;
constexpr double kHeight = 2.8;

}  // namespace

Scene MakeRoomScene(std::uint64_t seed, const SceneOptions& options, ThreadPool* pool,
                    const RenderCache* cache) {
  SceneBuilder b("room", seed, options);
  Rng& rng = b.rng();
  using Res = TextureResolution;

  // --- Textures ---
  const int bricks =
      b.AddTexture([](Rng r, const Res& res) { return MakeBrickTexture("bricks", r, res); });
  const int wallpaper =
      b.AddTexture([](Rng r, const Res& res) { return MakeWallpaperTexture("wallpaper", r, res); });
  const Colour plaster_a = Hsv(rng.Uniform(25, 50), rng.Uniform(0.06, 0.16), 0.8);
  const Colour plaster_b = Hsv(rng.Uniform(0, 360), rng.Uniform(0.08, 0.2), 0.72);
  const int plaster1 = b.AddTexture([plaster_a](Rng r, const Res& res) {
    return MakePlasterTexture("plaster", plaster_a, r, res);
  });
  const int plaster2 = b.AddTexture([plaster_b](Rng r, const Res& res) {
    return MakePlasterTexture("plaster", plaster_b, r, res);
  });
  const int planks =
      b.AddTexture([](Rng r, const Res& res) { return MakeWoodPlankTexture("planks", r, res); });
  const int ceiling =
      b.AddTexture([](Rng r, const Res& res) { return MakeCeilingTileTexture("ceiling", r, res); });
  const Colour oak = Hsv(rng.Uniform(28, 38), rng.Uniform(0.35, 0.5), rng.Uniform(0.6, 0.75));
  const Colour walnut = Hsv(rng.Uniform(18, 28), rng.Uniform(0.45, 0.6), rng.Uniform(0.28, 0.4));
  const int light_wood = b.AddTexture(
      [oak](Rng r, const Res& res) { return MakeWoodGrainTexture("oak", oak, r, res); });
  const int dark_wood = b.AddTexture(
      [walnut](Rng r, const Res& res) { return MakeWoodGrainTexture("walnut", walnut, r, res); });
  const Colour sofa_colour =
      Hsv(rng.Uniform(0, 360), rng.Uniform(0.2, 0.5), rng.Uniform(0.3, 0.55));
  const Colour cushion_colour =
      Hsv(rng.Uniform(0, 360), rng.Uniform(0.2, 0.6), rng.Uniform(0.4, 0.7));
  const int sofa_fabric = b.AddTexture([sofa_colour](Rng r, const Res& res) {
    return MakeFabricTexture("sofa", sofa_colour, r, res);
  });
  const int cushion_fabric = b.AddTexture([cushion_colour](Rng r, const Res& res) {
    return MakeFabricTexture("cushion", cushion_colour, r, res);
  });
  const int cardboard =
      b.AddTexture([](Rng r, const Res& res) { return MakeCardboardTexture("cardboard", r, res); });
  const int metal = b.AddTexture([](Rng r, const Res& res) {
    return MakeSmoothTexture("metal", Colour(0.25f, 0.25f, 0.27f), 0.05f, r, res);
  });
  const int white_paint = b.AddTexture([](Rng r, const Res& res) {
    return MakeSmoothTexture("white", Colour(0.85f, 0.85f, 0.83f), 0.02f, r, res);
  });
  const int lampshade = b.AddTexture([](Rng r, const Res& res) {
    return MakeFabricTexture("shade", Colour(0.85f, 0.8f, 0.68f), r, res);
  });
  const Vec2d rug_size(2.2, 1.6);
  const int rug = b.AddTexture([rug_size](Rng r, const Res& res) {
    return MakeRugTexture("rug", rug_size.x(), rug_size.y(), r, res);
  });
  const Vec2d panel_size(1.2, 0.6);
  const int panel = b.AddTexture([panel_size](Rng r, const Res& res) {
    return MakeLightPanelTexture("panel", panel_size.x(), panel_size.y(), r, res);
  });
  const Vec2d window_size(1.2, 1.1);
  const int window_view = b.AddTexture([window_size](Rng r, const Res& res) {
    return MakeWindowViewTexture("window", window_size.x(), window_size.y(), r, res);
  });
  const Vec2d door_size(0.9, 2.05);
  const int door = b.AddTexture([door_size](Rng r, const Res& res) {
    return MakeDoorTexture("door", door_size.x(), door_size.y(), r, res);
  });
  auto poster = [&](const Vec2d& size) {
    return b.AddTexture([size](Rng r, const Res& res) {
      return MakePosterTexture("poster", size.x(), size.y(), r, res);
    });
  };
  auto photo = [&](const Vec2d& size) {
    return b.AddTexture([size](Rng r, const Res& res) {
      return MakePhotoTexture("photo", size.x(), size.y(), r, res);
    });
  };

  const FaceStyle white = b.Style(white_paint);
  const FaceStyle metal_style = b.Style(metal);

  // --- Shell: four different walls, planks, ceiling tiles ---
  Primitive shell = MakeShell("room", Vec3d(0, 0, 0.5 * kHeight), Vec3d(kWidth, kDepth, kHeight));
  shell.faces[0] = b.Style(bricks);
  shell.faces[1] = b.Style(wallpaper);
  shell.faces[2] = b.Style(plaster1);
  shell.faces[3] = b.Style(plaster2);
  shell.faces[kBottomFace] = b.Style(planks);
  shell.faces[kTopFace] = b.Style(ceiling);
  b.Add(std::move(shell));
  const double skirting_h = 0.08;
  const double skirting_d = 0.015;
  b.Add(MakeBox("skirting-x", Vec3d(-0.5 * kWidth + 0.5 * skirting_d, 0, 0.5 * skirting_h),
                Vec3d(skirting_d, kDepth, skirting_h), 0.0, white));
  b.Add(MakeBox("skirting+x", Vec3d(0.5 * kWidth - 0.5 * skirting_d, 0, 0.5 * skirting_h),
                Vec3d(skirting_d, kDepth, skirting_h), 0.0, white));
  b.Add(MakeBox("skirting-y", Vec3d(0, -0.5 * kDepth + 0.5 * skirting_d, 0.5 * skirting_h),
                Vec3d(kWidth, skirting_d, skirting_h), 0.0, white));
  b.Add(MakeBox("skirting+y", Vec3d(0, 0.5 * kDepth - 0.5 * skirting_d, 0.5 * skirting_h),
                Vec3d(kWidth, skirting_d, skirting_h), 0.0, white));

  // --- Lights ---
  const Colour warm(1.06f, 1.0f, 0.9f);
  AddCeilingLight(b, "light0", Vec3d(-1.3, 0, kHeight), panel_size, panel, warm, white);
  AddCeilingLight(b, "light1", Vec3d(1.3, 0, kHeight), panel_size, panel, warm, white);

  // --- Floor: rug and coffee table in the middle ---
  Primitive rug_box = MakeBox("rug", Vec3d(0, 0, 0.005), Vec3d(rug_size.x(), rug_size.y(), 0.01),
                              0.0, b.Style(cushion_fabric));
  rug_box.faces[kTopFace] = b.Style(rug, Colour::Ones(), false);
  b.Add(std::move(rug_box));
  const Placement coffee{Vec3d(0.25 + rng.Uniform(-0.1, 0.1), -0.35 + rng.Uniform(-0.1, 0.1), 0.01),
                         rng.Uniform(-0.15, 0.15)};
  TableSpec coffee_spec;
  coffee_spec.size = Vec2d(1.0, 0.55);
  coffee_spec.height = 0.42;
  AddTable(b, "coffee_table", coffee, coffee_spec, b.Style(dark_wood), b.Style(dark_wood));
  for (int i = 0; i < 3; ++i) {
    const Vec2d size(0.22 - 0.02 * i, 0.16 - 0.01 * i);
    const int cover = poster(size);
    const Placement book{coffee(Vec3d(-0.2, 0.05, 0.42 + 0.03 * i)),
                         coffee.yaw + rng.Uniform(-0.3, 0.3)};
    Primitive box = book.Box("coffee_book" + std::to_string(i), Vec3d(0, 0, 0.015),
                             Vec3d(size.x(), size.y(), 0.03),
                             SceneBuilder::Plain(Hsv(rng.Uniform(0, 360), 0.5, 0.5)));
    box.faces[kTopFace] = b.Style(cover, Colour::Ones(), false);
    b.Add(std::move(box));
  }
  b.Add(MakeCylinder("mug", coffee(Vec3d(0.25, -0.05, 0.47)), 0.04, 0.1,
                     SceneBuilder::Plain(Hsv(rng.Uniform(0, 360), 0.6, 0.7))));

  // --- Sofa against −y, under a framed photograph ---
  AddSofa(b, "sofa", Placement{Vec3d(-0.5, -0.5 * kDepth + 0.46, 0), kPi}, Vec3d(2.0, 0.88, 0.9),
          b.Style(sofa_fabric), b.Style(cushion_fabric), b.Style(dark_wood));
  AddWallPicture(b, "sofa_photo", Vec3d(-0.5, -0.5 * kDepth, 1.55), Vec3d::UnitY(), Vec2d(0.9, 0.6),
                 photo(Vec2d(0.9, 0.6)), white, 0.04, &metal_style);
  AddFloorLamp(b, "floor_lamp", Placement{Vec3d(-2.2, -2.1, 0), 0.0}, metal_style,
               b.Style(lampshade));

  // --- Bookshelf against the brick wall (−x), a poster beside it ---
  ShelfSpec shelf;
  shelf.size = Vec3d(1.2, 0.32, 2.0);
  AddBookshelf(b, "bookshelf", Placement{Vec3d(-0.5 * kWidth + 0.165, 0.6, 0), 0.5 * kPi}, shelf,
               b.Style(light_wood));
  AddWallPicture(b, "brick_poster", Vec3d(-0.5 * kWidth, -1.2, 1.5), Vec3d::UnitX(),
                 Vec2d(0.5, 0.7), poster(Vec2d(0.5, 0.7)), white);

  // --- Cardboard boxes in the −x/+y corner ---
  double z = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Vec3d size(0.6 - 0.1 * i + rng.Uniform(-0.05, 0.05), 0.45 - 0.05 * i,
                     0.4 - 0.05 * i + rng.Uniform(-0.03, 0.03));
    b.Add(MakeBox(
        "carton" + std::to_string(i),
        Vec3d(-2.45 + rng.Uniform(-0.05, 0.05), 2.1 + rng.Uniform(-0.05, 0.05), z + 0.5 * size.z()),
        size, rng.Uniform(-0.25, 0.25), b.Style(cardboard)));
    z += size.z();
  }

  // --- Sideboard against +y with things on it, posters above ---
  const Placement sideboard{Vec3d(0.2, 0.5 * kDepth - 0.235, 0), 0.0};
  AddCabinet(b, "sideboard", sideboard, Vec3d(1.6, 0.45, 0.8), 2, 3, b.Style(dark_wood),
             b.Style(light_wood), metal_style);
  b.Add(sideboard.Cylinder("vase", Vec3d(-0.55, 0, 0.94), 0.06, 0.28,
                           SceneBuilder::Plain(Hsv(rng.Uniform(0, 360), 0.5, 0.6))));
  {
    Primitive frame =
        sideboard.Box("standing_photo", Vec3d(0.1, 0.05, 0.91), Vec3d(0.25, 0.02, 0.2),
                      SceneBuilder::Plain(Colour::Constant(0.1f)));
    frame.faces[2] = b.Style(photo(Vec2d(0.25, 0.2)), Colour::Ones(), false);
    b.Add(std::move(frame));
  }
  for (int i = 0; i < 4; ++i) {
    b.Add(
        sideboard.Box("stacked_book" + std::to_string(i), Vec3d(0.5, 0.02, 0.815 + 0.03 * i),
                      Vec3d(0.26 - 0.015 * i, 0.19, 0.03),
                      SceneBuilder::Plain(Hsv(rng.Uniform(0, 360), 0.55, rng.Uniform(0.3, 0.8)))));
  }
  AddWallPicture(b, "poster_a", Vec3d(-0.35, 0.5 * kDepth, 1.7), -Vec3d::UnitY(), Vec2d(0.6, 0.85),
                 poster(Vec2d(0.6, 0.85)), white);
  AddWallPicture(b, "poster_b", Vec3d(0.65, 0.5 * kDepth, 1.6), -Vec3d::UnitY(), Vec2d(0.5, 0.4),
                 photo(Vec2d(0.5, 0.4)), white, 0.03, &metal_style);
  AddWallPicture(b, "poster_c", Vec3d(1.85, 0.5 * kDepth, 1.55), -Vec3d::UnitY(), Vec2d(0.45, 0.6),
                 poster(Vec2d(0.45, 0.6)), white);

  // --- Wardrobe in the +x/−y corner, door and window on +x ---
  AddCabinet(b, "wardrobe", Placement{Vec3d(0.5 * kWidth - 0.31, -2.03, 0), -0.5 * kPi},
             Vec3d(0.9, 0.6, 2.0), 1, 2, b.Style(light_wood), b.Style(light_wood), metal_style);
  AddWallPicture(b, "door", Vec3d(0.5 * kWidth, -0.9, 0.5 * door_size.y()), -Vec3d::UnitX(),
                 door_size, door, white, 0.06, &white);
  b.Add(MakeBox("door_handle", Vec3d(0.5 * kWidth - 0.06, -0.9 + 0.33, 1.0),
                Vec3d(0.02, 0.12, 0.02), 0.0, metal_style));
  AddWallPicture(b, "window", Vec3d(0.5 * kWidth, 1.0, 1.55), -Vec3d::UnitX(), window_size,
                 window_view, white, 0.07, &white, /*emissive=*/true, 1.0f);
  b.Add(MakeBox("sill", Vec3d(0.5 * kWidth - 0.08, 1.0, 0.93), Vec3d(0.16, 1.5, 0.04), 0.0, white));
  AddWallPicture(b, "poster_d", Vec3d(0.5 * kWidth, 2.05, 1.5), -Vec3d::UnitX(), Vec2d(0.4, 0.55),
                 poster(Vec2d(0.4, 0.55)), white);

  // --- Dining table by the window, three chairs ---
  const Placement dining{Vec3d(1.9, 1.0, 0), rng.Uniform(-0.05, 0.05)};
  TableSpec dining_spec;
  dining_spec.size = Vec2d(1.3, 0.8);
  dining_spec.round_legs = true;
  dining_spec.leg_width = 0.045;
  AddTable(b, "dining_table", dining, dining_spec, b.Style(light_wood), metal_style);
  AddChair(b, "chair0", Placement{dining(Vec3d(-0.3, 0.62, 0)), dining.yaw},
           b.Style(cushion_fabric), b.Style(dark_wood));
  AddChair(b, "chair1", Placement{dining(Vec3d(0.3, 0.65, 0)), dining.yaw + 0.1},
           b.Style(cushion_fabric), b.Style(dark_wood));
  AddChair(b, "chair2", Placement{dining(Vec3d(0.1, -0.66, 0)), dining.yaw + kPi - 0.15},
           b.Style(cushion_fabric), b.Style(dark_wood));

  CameraRegion region;
  region.centre = Vec3d(0.0, 0.0, 1.4);
  region.half_range = Vec3d(1.1, 0.8, 0.12);
  region.yaw_deg = 90.0;
  region.yaw_spread_deg = 180.0;
  region.pitch_deg = -10.0;
  b.set_camera_region(region);
  return b.Build(pool, cache);
}

}  // namespace mgso::synth
