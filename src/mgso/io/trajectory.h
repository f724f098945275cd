#pragma once
// Trajectories in the TUM RGB-D text format: one pose per line,
//   timestamp tx ty tz qx qy qz qw
// (world_from_cam: the camera centre and orientation in the world), '#' starts a comment.
// MGSO's own trajectory.txt and keyframes.txt add a '# segment k' line wherever tracking was
// lost and re-initialized (each segment has its own world frame and scale).
//
// One writer for all of them: the timestamp as the shortest decimal that reads back exactly
// (a TUM time "1305031102.175304" stays as it is, a EuRoC time keeps its sub-microsecond
// digits), the pose with 9 significant digits.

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

// A trajectory in segments (MGSO's trajectory.txt).
struct TrajectorySegment {
  int id = 0;  // the k of '# segment k' (0 when the file has none)
  std::vector<TimedPose> poses;
};
struct SegmentedTrajectory {
  std::string source;  // the file, for messages
  std::vector<TrajectorySegment> segments;

  int size() const;  // poses over all segments
  std::vector<TimedPose> AllPoses() const;
};

// TUM text with optional '# segment k' lines; other '#' lines are comments. Throws
// InputError(source, line, problem) for a malformed line, a bad quaternion, timestamps that
// do not increase (across segments too), a malformed segment line, or a file without poses.
SegmentedTrajectory ParseSegmentedTrajectory(const std::string& text, const std::string& source);
// A TUM file as above, or a EuRoC CSV (timestamp_ns,x,y,z,qw,qx,qy,qz; one segment) when its
// first data line has commas.
SegmentedTrajectory ReadSegmentedTrajectory(const std::filesystem::path& path);
// `header_comment` first (one '# ' line), then each segment's '# segment k' line and poses.
std::string FormatSegmentedTrajectory(const SegmentedTrajectory& trajectory,
                                      const std::string& header_comment = "");

}  // namespace mgso::io
