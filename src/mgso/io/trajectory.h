#pragma once
// Trajectories in the TUM RGB-D text format: one pose per line,
//   timestamp tx ty tz qx qy qz qw
// (world_from_cam: the camera centre and orientation in the world), '#' starts a comment.

#include <filesystem>
#include <string>
#include <vector>

#include "mgso/io/dataset.h"

namespace mgso::io {

// Throws InputError(path, line, problem) for a malformed line (wrong token count, a
// non-number, a zero quaternion) or timestamps that do not increase.
std::vector<TimedPose> ReadTumTrajectory(const std::filesystem::path& path);
std::vector<TimedPose> ParseTumTrajectory(const std::string& text, const std::string& source);

// Full double precision for the timestamp and 9 significant digits for the pose; written to
// a temporary file and renamed into place.
void WriteTumTrajectory(const std::filesystem::path& path, const std::vector<TimedPose>& poses,
                        const std::string& header_comment = "");
std::string FormatTumTrajectory(const std::vector<TimedPose>& poses,
                                const std::string& header_comment = "");

}  // namespace mgso::io
