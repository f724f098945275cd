// The "office" scene: large flat low-texture areas (evenly painted walls and ceiling, plain
// desk tops) where the paper's Delaunay interpolation fills in depth, thin objects (legs,
// poles, monitor edges, blind slats), and enough textured items for photometric tracking.

#include <cmath>
#include <numbers>
#include <string>

#include "mgso/synth/furniture.h"
#include "mgso/synth/scene_builder.h"
#include "mgso/synth/scene_library.h"

namespace mgso::synth {
namespace {

// Office interior: x in [-3.5, 3.5], y in [-3, 3], z in [0, 2.7].
constexpr double kWidth = 7.0;
constexpr double kDepth = 6.0;
constexpr double kHeight = 2.7;

// Unevenness of the painted surfaces: a few tenths of a grey level per centimetre, which a
// gradient-based pixel selector rejects.
constexpr float kPaintUnevenness = 0.025f;

}  // namespace

Scene MakeOfficeScene(std::uint64_t seed, const SceneOptions& options, ThreadPool* pool,
                      const RenderCache* cache) {
  SceneBuilder b("office", seed, options);
  Rng& rng = b.rng();
  using Res = TextureResolution;

  // --- Textures ---
  const Colour wall_colour = Hsv(rng.Uniform(30, 60), rng.Uniform(0.03, 0.1), 0.82);
  const Colour accent_colour = Hsv(rng.Uniform(180, 240), rng.Uniform(0.1, 0.25), 0.7);
  const int paint = b.AddTexture([wall_colour](Rng r, const Res& res) {
    return MakePaintedTexture("paint", wall_colour, kPaintUnevenness, r, res);
  });
  const int accent_paint = b.AddTexture([accent_colour](Rng r, const Res& res) {
    return MakePaintedTexture("accent", accent_colour, kPaintUnevenness, r, res);
  });
  const int ceiling_paint = b.AddTexture([](Rng r, const Res& res) {
    return MakePaintedTexture("ceiling", Colour(0.88f, 0.88f, 0.87f), 0.6f * kPaintUnevenness, r,
                              res);
  });
  const int carpet =
      b.AddTexture([](Rng r, const Res& res) { return MakeCarpetTileTexture("carpet", r, res); });
  const Colour desk_colour =
      Hsv(rng.Uniform(30, 45), rng.Uniform(0.02, 0.08), rng.Uniform(0.55, 0.65));
  const int laminate = b.AddTexture([desk_colour](Rng r, const Res& res) {
    return MakeSmoothTexture("laminate", desk_colour, 0.015f, r, res);
  });
  const int metal = b.AddTexture([](Rng r, const Res& res) {
    return MakeSmoothTexture("metal", Colour(0.55f, 0.56f, 0.58f), 0.05f, r, res);
  });
  const int black_plastic = b.AddTexture([](Rng r, const Res& res) {
    return MakeSmoothTexture("plastic", Colour(0.06f, 0.06f, 0.07f), 0.1f, r, res);
  });
  const Colour chair_colour =
      Hsv(rng.Uniform(0, 360), rng.Uniform(0.3, 0.6), rng.Uniform(0.2, 0.4));
  const int chair_fabric = b.AddTexture([chair_colour](Rng r, const Res& res) {
    return MakeFabricTexture("chair", chair_colour, r, res);
  });
  const Colour shelf_wood =
      Hsv(rng.Uniform(28, 38), rng.Uniform(0.3, 0.45), rng.Uniform(0.55, 0.7));
  const int wood = b.AddTexture([shelf_wood](Rng r, const Res& res) {
    return MakeWoodGrainTexture("wood", shelf_wood, r, res);
  });
  const int cardboard =
      b.AddTexture([](Rng r, const Res& res) { return MakeCardboardTexture("cardboard", r, res); });
  const Vec2d whiteboard_size(1.8, 1.1);
  const int whiteboard = b.AddTexture([whiteboard_size](Rng r, const Res& res) {
    return MakeWhiteboardTexture("whiteboard", whiteboard_size.x(), whiteboard_size.y(), r, res);
  });
  const Vec2d rug_size(2.0, 1.4);
  const int rug = b.AddTexture([rug_size](Rng r, const Res& res) {
    return MakeRugTexture("rug", rug_size.x(), rug_size.y(), r, res);
  });
  const Vec2d panel_size(1.2, 0.6);
  const int panel = b.AddTexture([panel_size](Rng r, const Res& res) {
    return MakeLightPanelTexture("panel", panel_size.x(), panel_size.y(), r, res);
  });
  const Vec2d window_size(2.0, 1.3);
  const int window_view = b.AddTexture([window_size](Rng r, const Res& res) {
    return MakeWindowViewTexture("window", window_size.x(), window_size.y(), r, res);
  });
  const Vec2d door_size(0.9, 2.05);
  const int door = b.AddTexture([door_size](Rng r, const Res& res) {
    return MakeDoorTexture("door", door_size.x(), door_size.y(), r, res);
  });
  const Vec2d screen_size(0.52, 0.3);
  auto screen = [&] {
    return b.AddTexture([screen_size](Rng r, const Res& res) {
      return MakeScreenTexture("screen", screen_size.x(), screen_size.y(), r, res);
    });
  };
  auto poster = [&](const Vec2d& size) {
    return b.AddTexture([size](Rng r, const Res& res) {
      return MakePosterTexture("poster", size.x(), size.y(), r, res);
    });
  };

  const FaceStyle metal_style = b.Style(metal);
  const FaceStyle plastic = b.Style(black_plastic);
  const FaceStyle desk_top = b.Style(laminate);
  const FaceStyle white = SceneBuilder::Plain(Colour(0.86f, 0.86f, 0.85f));

  // --- Shell: painted walls (one accent wall), painted ceiling, carpet tiles ---
  Primitive shell = MakeShell("office", Vec3d(0, 0, 0.5 * kHeight), Vec3d(kWidth, kDepth, kHeight));
  shell.faces[0] = b.Style(paint);
  shell.faces[1] = b.Style(paint);
  shell.faces[2] = b.Style(accent_paint);
  shell.faces[3] = b.Style(paint);
  shell.faces[kBottomFace] = b.Style(carpet);
  shell.faces[kTopFace] = b.Style(ceiling_paint);
  b.Add(std::move(shell));

  // --- Lights: four panels ---
  const Colour cool(0.98f, 1.0f, 1.04f);
  for (int i = 0; i < 4; ++i) {
    const Vec3d centre((i % 2 == 0 ? -1.6 : 1.6), (i < 2 ? -1.3 : 1.3), kHeight);
    AddCeilingLight(b, "light" + std::to_string(i), centre, panel_size, panel, cool, white);
  }

  // --- Rug in the middle, a round meeting table on it ---
  Primitive rug_box = MakeBox("rug", Vec3d(0.3, -0.2, 0.005),
                              Vec3d(rug_size.x(), rug_size.y(), 0.01), 0.0, b.Style(chair_fabric));
  rug_box.faces[kTopFace] = b.Style(rug, Colour::Ones(), false);
  b.Add(std::move(rug_box));
  const Placement meeting{Vec3d(1.0 + rng.Uniform(-0.1, 0.1), -0.5 + rng.Uniform(-0.1, 0.1), 0.01),
                          0.0};
  AddRoundTable(b, "meeting_table", meeting, 0.45, 0.73, desk_top, metal_style);
  b.Add(MakeCylinder("cup", meeting(Vec3d(0.15, 0.1, 0.77)), 0.04, 0.09,
                     SceneBuilder::Plain(Colour(0.9f, 0.9f, 0.88f))));

  // --- Two desks along −x with monitors, lamps and chairs ---
  TableSpec desk;
  desk.size = Vec2d(1.4, 0.7);
  desk.height = 0.74;
  desk.round_legs = true;
  desk.leg_width = 0.036;
  desk.leg_inset = 0.03;
  for (int i = 0; i < 2; ++i) {
    const std::string name = "desk" + std::to_string(i);
    // Back of the desk against the −x wall: local +y → world −x.
    const Placement at{Vec3d(-0.5 * kWidth + 0.36, i == 0 ? 1.1 : -1.0, 0), 0.5 * kPi};
    AddTable(b, name, at, desk, desk_top, metal_style);
    const Placement top{at(Vec3d(rng.Uniform(-0.15, 0.15), 0.12, desk.height)), at.yaw};
    AddMonitor(b, name + "/monitor", top, screen(), plastic);
    b.Add(at.Box(name + "/keyboard", Vec3d(0, -0.15, desk.height + 0.012), Vec3d(0.44, 0.14, 0.024),
                 plastic));
    for (int k = 0; k < 3; ++k) {  // a few sheets of paper
      b.Add(MakeBox(name + "/paper" + std::to_string(k),
                    at(Vec3d(0.45 + rng.Uniform(-0.05, 0.05), -0.1 + rng.Uniform(-0.05, 0.05),
                             desk.height + 0.001 + 0.001 * k)),
                    Vec3d(0.21, 0.297, 0.001), at.yaw + rng.Uniform(-0.4, 0.4),
                    SceneBuilder::Plain(Colour::Constant(0.9f))));
    }
    if (i == 0) {
      AddDeskLamp(b, name + "/lamp", Placement{at(Vec3d(-0.55, 0.2, desk.height)), at.yaw + 0.3},
                  metal_style, plastic);
    } else {
      for (int k = 0; k < 5; ++k) {
        b.Add(at.Box(name + "/binder" + std::to_string(k),
                     Vec3d(-0.6 + 0.055 * k, 0.22, desk.height + 0.16), Vec3d(0.05, 0.25, 0.32),
                     SceneBuilder::Plain(Hsv(rng.Uniform(0, 360), 0.6, rng.Uniform(0.3, 0.7)))));
      }
    }
    AddOfficeChair(b, name + "/chair",
                   Placement{at(Vec3d(rng.Uniform(-0.1, 0.1), -0.7, 0)),
                             at.yaw + kPi + rng.Uniform(-0.5, 0.5)},
                   b.Style(chair_fabric), metal_style);
  }
  b.Add(MakeCylinder("bin", Vec3d(-0.5 * kWidth + 0.25, 0.05, 0.17), 0.14, 0.34, plastic));

  // --- A third desk against +y, beside the whiteboard ---
  {
    const Placement at{Vec3d(1.6, 0.5 * kDepth - 0.36, 0), 0.0};  // back at +y
    TableSpec side_desk = desk;
    side_desk.size = Vec2d(1.6, 0.7);
    AddTable(b, "desk2", at, side_desk, desk_top, metal_style);
    AddMonitor(b, "desk2/monitor", Placement{at(Vec3d(0.2, 0.12, desk.height)), at.yaw}, screen(),
               plastic);
    AddOfficeChair(b, "desk2/chair", Placement{at(Vec3d(0.1, -0.75, 0)), at.yaw + kPi + 0.4},
                   b.Style(chair_fabric), metal_style);
    b.Add(MakeBox("desk2/carton", at(Vec3d(-0.55, 0.0, 0.2)), Vec3d(0.45, 0.35, 0.4), at.yaw + 0.1,
                  b.Style(cardboard)));
  }

  // --- Whiteboard and posters on +y ---
  const FaceStyle aluminium = SceneBuilder::Plain(Colour(0.7f, 0.7f, 0.72f));
  AddWallPicture(b, "whiteboard", Vec3d(-1.2, 0.5 * kDepth, 1.45), -Vec3d::UnitY(), whiteboard_size,
                 whiteboard, aluminium, 0.02, &aluminium);
  b.Add(MakeBox("marker_tray", Vec3d(-1.2, 0.5 * kDepth - 0.05, 0.86), Vec3d(0.8, 0.06, 0.02), 0.0,
                aluminium));
  AddWallPicture(b, "poster_a", Vec3d(1.6, 0.5 * kDepth, 1.6), -Vec3d::UnitY(), Vec2d(0.6, 0.8),
                 poster(Vec2d(0.6, 0.8)), white);

  // --- Bookshelf and filing cabinet on +x, a poster and the door ---
  ShelfSpec shelf;
  shelf.size = Vec3d(1.6, 0.34, 2.0);
  AddBookshelf(b, "bookshelf", Placement{Vec3d(0.5 * kWidth - 0.175, 0.3, 0), -0.5 * kPi}, shelf,
               b.Style(wood));
  AddCabinet(b, "filing_cabinet", Placement{Vec3d(0.5 * kWidth - 0.31, -1.6, 0), -0.5 * kPi},
             Vec3d(0.5, 0.6, 1.3), 4, 1, metal_style, metal_style, plastic);
  AddWallPicture(b, "poster_b", Vec3d(0.5 * kWidth, -2.4, 1.55), -Vec3d::UnitX(), Vec2d(0.5, 0.7),
                 poster(Vec2d(0.5, 0.7)), white);
  AddWallPicture(b, "door", Vec3d(0.5 * kWidth, 2.2, 0.5 * door_size.y()), -Vec3d::UnitX(),
                 door_size, door, white, 0.06, &white);
  b.Add(MakeBox("door_handle", Vec3d(0.5 * kWidth - 0.06, 2.2 - 0.33, 1.0), Vec3d(0.02, 0.12, 0.02),
                0.0, metal_style));

  // --- Window with blinds on −y, a poster, a floor lamp and a coat stand ---
  const Vec3d window_centre(0.9, -0.5 * kDepth, 1.5);
  AddWallPicture(b, "window", window_centre, Vec3d::UnitY(), window_size, window_view, white, 0.06,
                 &white, /*emissive=*/true, 1.0f);
  const int slats = 14;
  for (int i = 0; i < slats; ++i) {
    const double zs =
        window_centre.z() + 0.5 * window_size.y() - (i + 0.5) * window_size.y() / slats;
    b.Add(MakeBox("blind" + std::to_string(i), Vec3d(window_centre.x(), -0.5 * kDepth + 0.06, zs),
                  Vec3d(window_size.x(), 0.03, 0.035), 0.0, white));
  }
  for (int i = 0; i < 2; ++i) {  // the cords of the blind: very thin
    b.Add(MakeCylinder(
        "blind_cord" + std::to_string(i),
        Vec3d(window_centre.x() + (i ? 0.6 : -0.6), -0.5 * kDepth + 0.06, window_centre.z()), 0.003,
        window_size.y(), white));
  }
  AddWallPicture(b, "poster_c", Vec3d(-1.6, -0.5 * kDepth, 1.5), Vec3d::UnitY(), Vec2d(0.7, 0.5),
                 poster(Vec2d(0.7, 0.5)), white);
  AddFloorLamp(b, "floor_lamp", Placement{Vec3d(-0.4, -2.6, 0), 0.0}, metal_style, white);
  {
    const Vec3d base(-0.5 * kWidth + 0.35, -2.6, 0);
    b.Add(MakeCylinder("coat_stand/base", base + Vec3d(0, 0, 0.015), 0.2, 0.03, metal_style));
    b.Add(MakeCylinder("coat_stand/pole", base + Vec3d(0, 0, 0.9), 0.015, 1.8, metal_style));
    for (int k = 0; k < 4; ++k) {
      const double a = 0.5 * kPi * k + 0.3;
      b.Add(MakeCylinder("coat_stand/hook" + std::to_string(k),
                         base + Vec3d(0.08 * std::cos(a), 0.08 * std::sin(a), 1.7), 0.008, 0.16,
                         metal_style, Vec3d(std::cos(a), std::sin(a), 0.6)));
    }
  }

  CameraRegion region;
  region.centre = Vec3d(0.0, 0.0, 1.42);
  region.half_range = Vec3d(1.2, 0.9, 0.1);
  region.yaw_deg = 90.0;
  region.yaw_spread_deg = 180.0;
  region.pitch_deg = -10.0;
  b.set_camera_region(region);
  return b.Build(pool, cache);
}

}  // namespace mgso::synth
