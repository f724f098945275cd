#pragma once
// Coloured point clouds as binary little-endian PLY (what `mgso odometry` and `mgso run`
// write as points.ply; MeshLab, CloudCompare and Open3D read it):
//   x y z (float), red green blue (uchar), source (uchar), keyframe (int), confidence (float)
// `source` says how a point was made (0 active, 1 marginalized, 2 extra, 3 interpolated).

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mgso/geometry/types.h"

namespace mgso::io {

struct CloudPoint {
  Vec3f position = Vec3f::Zero();
  std::array<std::uint8_t, 3> rgb{};
  std::uint8_t source = 0;
  std::int32_t keyframe = -1;
  float confidence = 0.0f;
};

// Written to a temporary file and renamed into place.
void WritePointCloudPly(const std::filesystem::path& path, const std::vector<CloudPoint>& points);
// Reads files written by WritePointCloudPly, and any binary little-endian or ASCII PLY whose
// vertices have at least x y z (red green blue and the other properties optional, any order).
// InputError naming the file for a malformed header or a short body.
std::vector<CloudPoint> ReadPointCloudPly(const std::filesystem::path& path);
// The same for a file's bytes already in memory; `source` names them in errors.
std::vector<CloudPoint> ParsePointCloudPly(const std::string& data, const std::string& source);

}  // namespace mgso::io
