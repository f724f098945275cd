#include "mgso/synth/furniture.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mgso::synth {

void AddTable(SceneBuilder& b, const std::string& name, const Placement& at, const TableSpec& spec,
              const FaceStyle& top, const FaceStyle& legs) {
  const double w = spec.size.x();
  const double d = spec.size.y();
  b.Add(at.Box(name + "/top", Vec3d(0, 0, spec.height - 0.5 * spec.top_thickness),
               Vec3d(w, d, spec.top_thickness), top));
  const double leg_h = spec.height - spec.top_thickness;
  const double lx = 0.5 * w - spec.leg_inset - 0.5 * spec.leg_width;
  const double ly = 0.5 * d - spec.leg_inset - 0.5 * spec.leg_width;
  for (int i = 0; i < 4; ++i) {
    const Vec3d local((i & 1) ? lx : -lx, (i & 2) ? ly : -ly, 0.5 * leg_h);
    const std::string leg_name = name + "/leg" + std::to_string(i);
    if (spec.round_legs) {
      b.Add(at.Cylinder(leg_name, local, 0.5 * spec.leg_width, leg_h, legs));
    } else {
      b.Add(at.Box(leg_name, local, Vec3d(spec.leg_width, spec.leg_width, leg_h), legs));
    }
  }
  // An apron under the top stiffens real tables and gives the legs a frame.
  if (!spec.round_legs) {
    const double apron_h = 0.08;
    const double z = leg_h - 0.5 * apron_h;
    b.Add(at.Box(name + "/apron_front", Vec3d(0, -ly, z), Vec3d(2 * lx, 0.02, apron_h), legs));
    b.Add(at.Box(name + "/apron_back", Vec3d(0, ly, z), Vec3d(2 * lx, 0.02, apron_h), legs));
  }
}

void AddRoundTable(SceneBuilder& b, const std::string& name, const Placement& at, double radius,
                   double height, const FaceStyle& top, const FaceStyle& metal) {
  b.Add(at.Cylinder(name + "/top", Vec3d(0, 0, height - 0.015), radius, 0.03, top));
  b.Add(
      at.Cylinder(name + "/pole", Vec3d(0, 0, 0.5 * (height - 0.03)), 0.03, height - 0.03, metal));
  b.Add(at.Cylinder(name + "/foot", Vec3d(0, 0, 0.012), 0.3, 0.024, metal));
}

void AddChair(SceneBuilder& b, const std::string& name, const Placement& at, const FaceStyle& seat,
              const FaceStyle& frame) {
  const double seat_z = 0.45;
  b.Add(at.Box(name + "/seat", Vec3d(0, 0, seat_z - 0.02), Vec3d(0.44, 0.42, 0.04), seat));
  for (int i = 0; i < 4; ++i) {
    const Vec3d local((i & 1) ? 0.19 : -0.19, (i & 2) ? 0.18 : -0.18, 0.5 * (seat_z - 0.04));
    b.Add(at.Cylinder(name + "/leg" + std::to_string(i), local, 0.017, seat_z - 0.04, frame));
  }
  for (int i = 0; i < 2; ++i) {
    b.Add(at.Box(name + "/post" + std::to_string(i), Vec3d(i ? 0.19 : -0.19, 0.195, seat_z + 0.23),
                 Vec3d(0.03, 0.03, 0.46), frame));
  }
  b.Add(at.Box(name + "/rail", Vec3d(0, 0.195, seat_z + 0.4), Vec3d(0.35, 0.02, 0.1), frame));
  for (int i = 0; i < 3; ++i) {
    b.Add(at.Box(name + "/slat" + std::to_string(i), Vec3d(-0.1 + 0.1 * i, 0.195, seat_z + 0.2),
                 Vec3d(0.025, 0.015, 0.3), frame));
  }
}

void AddOfficeChair(SceneBuilder& b, const std::string& name, const Placement& at,
                    const FaceStyle& fabric, const FaceStyle& metal) {
  for (int k = 0; k < 5; ++k) {
    const Placement spoke{at.origin, at.yaw + k * 2.0 * std::numbers::pi / 5.0};
    b.Add(spoke.Box(name + "/spoke" + std::to_string(k), Vec3d(0.16, 0, 0.055),
                    Vec3d(0.3, 0.04, 0.03), metal));
    b.Add(spoke.Cylinder(name + "/caster" + std::to_string(k), Vec3d(0.3, 0, 0.02), 0.022, 0.04,
                         metal));
  }
  b.Add(at.Cylinder(name + "/pole", Vec3d(0, 0, 0.25), 0.025, 0.36, metal));
  b.Add(at.Box(name + "/seat", Vec3d(0, 0, 0.47), Vec3d(0.48, 0.46, 0.08), fabric));
  b.Add(at.Box(name + "/support", Vec3d(0, 0.25, 0.6), Vec3d(0.05, 0.025, 0.3), metal));
  b.Add(at.Box(name + "/back", Vec3d(0, 0.25, 0.88), Vec3d(0.45, 0.05, 0.48), fabric));
}

void AddBookshelf(SceneBuilder& b, const std::string& name, const Placement& at,
                  const ShelfSpec& spec, const FaceStyle& frame) {
  const double w = spec.size.x();
  const double d = spec.size.y();
  const double h = spec.size.z();
  const double t = spec.board;
  for (int i = 0; i < 2; ++i) {
    b.Add(at.Box(name + "/side" + std::to_string(i),
                 Vec3d((i ? 1 : -1) * (0.5 * w - 0.5 * t), 0, 0.5 * h), Vec3d(t, d, h), frame));
  }
  b.Add(
      at.Box(name + "/back", Vec3d(0, 0.5 * d - 0.005, 0.5 * h), Vec3d(w - 2 * t, 0.01, h), frame));
  const double inner_w = w - 2 * t;
  const double level_h = (h - (spec.levels + 1) * t) / spec.levels;
  for (int level = 0; level <= spec.levels; ++level) {
    const double z = level * (level_h + t) + 0.5 * t;
    b.Add(at.Box(name + "/board" + std::to_string(level), Vec3d(0, 0, z),
                 Vec3d(inner_w, d - 0.01, t), frame));
  }
  if (!spec.books) return;
  for (int level = 0; level < spec.levels; ++level) {
    if (!b.rng().Bernoulli(0.9)) continue;
    const double row_w = inner_w * b.rng().Uniform(0.55, 0.98);
    const double row_h = level_h - 0.015;
    const double x = (b.rng().Bernoulli(0.5) ? -1 : 1) * 0.5 * (inner_w - row_w);
    const double row_d = std::min(0.22, d - 0.06);
    const int texture = b.AddTexture([row_w, row_h](Rng rng, const TextureResolution& res) {
      return MakeBookRowTexture("books", row_w, row_h, rng, res);
    });
    const double base_z = level * (level_h + t) + t;
    FaceStyle pages = SceneBuilder::Plain(Colour(0.12f, 0.11f, 0.1f));
    Primitive row = at.Box(name + "/books" + std::to_string(level),
                           Vec3d(x, 0.5 * d - 0.01 - 0.5 * row_d, base_z + 0.5 * row_h),
                           Vec3d(row_w, row_d, row_h), pages);
    row.faces[2] = b.Style(texture, Colour::Ones(), /*random_offset=*/false);  // front (−y)
    b.Add(std::move(row));
  }
}

void AddCabinet(SceneBuilder& b, const std::string& name, const Placement& at, const Vec3d& size,
                int rows, int columns, const FaceStyle& body, const FaceStyle& fronts,
                const FaceStyle& handles) {
  const double plinth = 0.06;
  b.Add(at.Box(name + "/body", Vec3d(0, 0, 0.5 * size.z()), size, body));
  const double gap = 0.004;
  const double fw = size.x() / columns;
  const double fh = (size.z() - plinth) / rows;
  const double front_y = -0.5 * size.y() - 0.01;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      const double cx = -0.5 * size.x() + (c + 0.5) * fw;
      const double cz = plinth + (r + 0.5) * fh;
      const std::string id = std::to_string(r) + "_" + std::to_string(c);
      b.Add(at.Box(name + "/front" + id, Vec3d(cx, front_y, cz),
                   Vec3d(fw - 2 * gap, 0.02, fh - 2 * gap), fronts));
      // Drawers get a centred bar handle; tall doors a vertical one towards the middle.
      const bool door = fh > 0.45;
      const double hx = door ? cx + (c % 2 == 0 ? 0.4 : -0.4) * fw : cx;
      const Vec3d handle_size = door ? Vec3d(0.02, 0.025, 0.16) : Vec3d(0.14, 0.025, 0.02);
      b.Add(at.Box(name + "/handle" + id, Vec3d(hx, front_y - 0.0225, door ? cz : cz + 0.25 * fh),
                   handle_size, handles));
    }
  }
}

void AddSofa(SceneBuilder& b, const std::string& name, const Placement& at, const Vec3d& size,
             const FaceStyle& fabric, const FaceStyle& cushions, const FaceStyle& legs) {
  const double w = size.x();
  const double d = size.y();
  const double leg = 0.06;
  for (int i = 0; i < 4; ++i) {
    b.Add(at.Cylinder(
        name + "/leg" + std::to_string(i),
        Vec3d((i & 1 ? 1 : -1) * (0.5 * w - 0.08), (i & 2 ? 1 : -1) * (0.5 * d - 0.08), 0.5 * leg),
        0.025, leg, legs));
  }
  b.Add(at.Box(name + "/base", Vec3d(0, 0, leg + 0.15), Vec3d(w, d, 0.3), fabric));
  const double arm = 0.18;
  for (int i = 0; i < 2; ++i) {
    b.Add(at.Box(name + "/arm" + std::to_string(i),
                 Vec3d((i ? 1 : -1) * (0.5 * w - 0.5 * arm), 0, leg + 0.3 + 0.12),
                 Vec3d(arm, d, 0.24), fabric));
  }
  const double back_d = 0.22;
  b.Add(at.Box(name + "/back", Vec3d(0, 0.5 * d - 0.5 * back_d, leg + 0.3 + 0.25),
               Vec3d(w - 2 * arm, back_d, 0.5), fabric));
  const int n = w > 1.6 ? 3 : 2;
  const double cw = (w - 2 * arm) / n;
  for (int i = 0; i < n; ++i) {
    b.Add(at.Box(name + "/cushion" + std::to_string(i),
                 Vec3d(-0.5 * w + arm + (i + 0.5) * cw, -0.5 * back_d, leg + 0.3 + 0.06),
                 Vec3d(cw - 0.015, d - back_d - 0.01, 0.12), cushions));
  }
}

void AddWallPicture(SceneBuilder& b, const std::string& name, const Vec3d& centre_on_wall,
                    const Vec3d& inward_normal, const Vec2d& size, int texture,
                    const FaceStyle& edge, double frame_width, const FaceStyle* frame,
                    bool emissive, float emission) {
  const Vec3d n = Vec3d(inward_normal.x(), inward_normal.y(), 0.0).normalized();
  const double yaw = std::atan2(n.y(), n.x());
  // Local +x is the wall normal, so face 1 (+x) is the front, with u along local +y.
  double depth = 0.004;
  if (frame != nullptr && frame_width > 0.0) {
    const double frame_depth = 0.025;
    b.Add(MakeBox(name + "/frame", centre_on_wall + (0.003 + 0.5 * frame_depth) * n,
                  Vec3d(frame_depth, size.x() + 2 * frame_width, size.y() + 2 * frame_width), yaw,
                  *frame));
    depth = frame_depth + 0.004;
  }
  Primitive board = MakeBox(name, centre_on_wall + (0.003 + 0.5 * depth) * n,
                            Vec3d(depth, size.x(), size.y()), yaw, edge);
  board.faces[1] = emissive ? b.Emissive(texture, emission)
                            : b.Style(texture, Colour::Ones(), /*random_offset=*/false);
  b.Add(std::move(board));
}

void AddCeilingLight(SceneBuilder& b, const std::string& name, const Vec3d& centre,
                     const Vec2d& size, int texture, const Colour& colour, const FaceStyle& frame) {
  const double thickness = 0.02;
  Primitive panel = MakeBox(name, centre - Vec3d(0, 0, 0.5 * thickness),
                            Vec3d(size.x(), size.y(), thickness), 0.0, frame);
  panel.faces[kBottomFace] = b.Emissive(texture, 1.0f);
  b.Add(std::move(panel));
  AreaLight light;
  // Just below the diffuser, so shadow rays towards it do not hit the panel itself.
  light.centre = centre - Vec3d(0, 0, thickness + 0.002);
  light.half_u = Vec3d(0.5 * size.x(), 0, 0);
  light.half_v = Vec3d(0, 0.5 * size.y(), 0);
  light.normal = -Vec3d::UnitZ();
  light.colour = colour;
  b.AddLight(light);
}

void AddMonitor(SceneBuilder& b, const std::string& name, const Placement& at, int screen_texture,
                const FaceStyle& plastic) {
  b.Add(at.Box(name + "/foot", Vec3d(0, 0.04, 0.006), Vec3d(0.22, 0.16, 0.012), plastic));
  b.Add(at.Cylinder(name + "/neck", Vec3d(0, 0.06, 0.16), 0.016, 0.3, plastic));
  const Vec3d body_size(0.56, 0.035, 0.34);
  const double body_z = 0.4;
  b.Add(at.Box(name + "/body", Vec3d(0, 0.03, body_z), body_size, plastic));
  const double w = 0.52;
  const double h = 0.3;
  Primitive screen =
      at.Box(name + "/screen", Vec3d(0, 0.03 - 0.5 * body_size.y() - 0.002, body_z + 0.01),
             Vec3d(w, 0.004, h), plastic);
  screen.faces[2] = b.Emissive(screen_texture, 0.85f);  // front (−y)
  b.Add(std::move(screen));
}

void AddDeskLamp(SceneBuilder& b, const std::string& name, const Placement& at,
                 const FaceStyle& metal, const FaceStyle& shade) {
  b.Add(at.Cylinder(name + "/base", Vec3d(0, 0, 0.01), 0.07, 0.02, metal));
  b.Add(at.Cylinder(name + "/pole", Vec3d(0, 0, 0.21), 0.007, 0.38, metal));
  b.Add(at.Box(name + "/arm", Vec3d(0, -0.11, 0.405), Vec3d(0.014, 0.24, 0.014), metal));
  b.Add(at.Cylinder(name + "/head", Vec3d(0, -0.23, 0.36), 0.05, 0.09, shade));
}

void AddFloorLamp(SceneBuilder& b, const std::string& name, const Placement& at,
                  const FaceStyle& metal, const FaceStyle& shade) {
  b.Add(at.Cylinder(name + "/base", Vec3d(0, 0, 0.015), 0.16, 0.03, metal));
  b.Add(at.Cylinder(name + "/pole", Vec3d(0, 0, 0.8), 0.012, 1.54, metal));
  b.Add(at.Cylinder(name + "/shade", Vec3d(0, 0, 1.65), 0.2, 0.28, shade));
}

}  // namespace mgso::synth
