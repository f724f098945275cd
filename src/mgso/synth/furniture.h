#pragma once
// Furniture made of boxes and cylinders, shared by the scenes. Each piece stands at a
// Placement (scene_builder.h): local x along its width, y along its depth with the front at
// −y, z up from the floor (or from the desk top it stands on).

#include <string>

#include "mgso/synth/scene_builder.h"

namespace mgso::synth {

struct TableSpec {
  Vec2d size = Vec2d(1.2, 0.7);  // width (local x), depth (local y)
  double height = 0.75;          // to the top surface
  double top_thickness = 0.035;
  double leg_width = 0.05;  // box side, or cylinder diameter with round_legs
  bool round_legs = false;
  double leg_inset = 0.04;  // from the edge of the top to the leg's edge
};
void AddTable(SceneBuilder& b, const std::string& name, const Placement& at, const TableSpec& spec,
              const FaceStyle& top, const FaceStyle& legs);

// A round table on a single pole and a disc foot.
void AddRoundTable(SceneBuilder& b, const std::string& name, const Placement& at, double radius,
                   double height, const FaceStyle& top, const FaceStyle& metal);

// A dining chair with four thin round legs and a slatted back (at local +y).
void AddChair(SceneBuilder& b, const std::string& name, const Placement& at, const FaceStyle& seat,
              const FaceStyle& frame);

// An office chair: a five-spoke base of thin bars, a gas-spring pole, seat and back (+y).
void AddOfficeChair(SceneBuilder& b, const std::string& name, const Placement& at,
                    const FaceStyle& fabric, const FaceStyle& metal);

// A shelf unit with its back at local +y; with books, every level gets a row of book spines
// (each its own texture).
struct ShelfSpec {
  Vec3d size = Vec3d(1.0, 0.32, 1.9);
  int levels = 5;
  double board = 0.025;
  bool books = true;
};
void AddBookshelf(SceneBuilder& b, const std::string& name, const Placement& at,
                  const ShelfSpec& spec, const FaceStyle& frame);

// A cabinet with rows × columns of drawer fronts (or doors) and handles on its front.
void AddCabinet(SceneBuilder& b, const std::string& name, const Placement& at, const Vec3d& size,
                int rows, int columns, const FaceStyle& body, const FaceStyle& fronts,
                const FaceStyle& handles);

// A sofa: base, cushions, back (+y) and arms.
void AddSofa(SceneBuilder& b, const std::string& name, const Placement& at, const Vec3d& size,
             const FaceStyle& fabric, const FaceStyle& cushions, const FaceStyle& legs);

// A picture hanging on a vertical wall: a thin board whose front face (towards
// inward_normal, which must be horizontal) shows `texture` upright over width × height,
// optionally in a frame of the given width.
void AddWallPicture(SceneBuilder& b, const std::string& name, const Vec3d& centre_on_wall,
                    const Vec3d& inward_normal, const Vec2d& size, int texture,
                    const FaceStyle& edge, double frame_width = 0.0,
                    const FaceStyle* frame = nullptr, bool emissive = false, float emission = 1.0f);

// A ceiling light panel (emissive, showing `texture`) and the area light it is; `centre` is
// on the ceiling.
void AddCeilingLight(SceneBuilder& b, const std::string& name, const Vec3d& centre,
                     const Vec2d& size, int texture, const Colour& colour, const FaceStyle& frame);

// A monitor standing on a desk top (Placement z = the desk surface), its screen (emissive,
// showing `screen_texture`) facing local −y.
void AddMonitor(SceneBuilder& b, const std::string& name, const Placement& at, int screen_texture,
                const FaceStyle& plastic);

// A desk lamp (Placement on a desk top) and a floor lamp: thin poles.
void AddDeskLamp(SceneBuilder& b, const std::string& name, const Placement& at,
                 const FaceStyle& metal, const FaceStyle& shade);
void AddFloorLamp(SceneBuilder& b, const std::string& name, const Placement& at,
                  const FaceStyle& metal, const FaceStyle& shade);

}  // namespace mgso::synth
