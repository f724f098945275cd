// Files MGSO writes and reads back, or reads from other tools: trajectories, 3DGS maps and
// point clouds (PLY, ascii and binary).

#include "mgso/io/dataset_files.h"
#include "mgso/io/point_cloud_ply.h"
#include "mgso/io/trajectory.h"
#include "mgso/splat/splat_ply.h"

#include "fuzz/fuzz_targets.h"
#include "fuzz/fuzz_util.h"

namespace mgso::fuzz {

int FuzzTrajectory(const std::uint8_t* data, std::size_t size) {
  const std::string text = AsString(data, size);
  ExpectOnlyInputErrors([&] { io::ParseTumTrajectory(text, "fuzz.txt"); });
  ExpectOnlyInputErrors([&] { io::ParseSegmentedTrajectory(text, "fuzz.txt"); });
  // Through the files: TUM or EuRoC CSV, by the first data line (ground truth, mgso eval).
  const std::filesystem::path path = FreshScratchFolder("trajectory") / "trajectory.txt";
  WriteFile(path, text);
  ExpectOnlyInputErrors([&] { io::ReadGroundTruthFile(path); });
  ExpectOnlyInputErrors([&] { io::ReadSegmentedTrajectory(path); });
  return 0;
}

int FuzzSplatPly(const std::uint8_t* data, std::size_t size) {
  ExpectOnlyInputErrors([&] { splat::ParseSplatPly(AsString(data, size), "fuzz.ply"); });
  return 0;
}

int FuzzPointCloudPly(const std::uint8_t* data, std::size_t size) {
  ExpectOnlyInputErrors([&] { io::ParsePointCloudPly(AsString(data, size), "fuzz.ply"); });
  return 0;
}

}  // namespace mgso::fuzz
