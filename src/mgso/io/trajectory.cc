#include "mgso/io/trajectory.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string_view>

#include "mgso/geometry/quaternion.h"
#include "mgso/io/config.h"
#include "mgso/io/dataset_files.h"
#include "mgso/io/text_lines.h"
#include "mgso/util/error.h"

namespace mgso::io {

namespace {

// One "timestamp tx ty tz qx qy qz qw" line.
TimedPose ParsePoseLine(const TextLine& line, const std::string& source) {
  const std::vector<double> v = ParseNumbers(line, source);
  if (v.size() != 8) {
    throw InputError(
        source, line.number,
        "expected 8 numbers 'timestamp tx ty tz qx qy qz qw', got " + std::to_string(v.size()));
  }
  RequirePlausiblePosition(v[1], v[2], v[3], source, line.number);
  Eigen::Quaterniond q;
  try {
    q = NormalizedQuaternion(QuaternionFromXyzw(v[4], v[5], v[6], v[7]));
  } catch (const std::invalid_argument&) {
    throw InputError(source, line.number, "the quaternion is zero or not finite");
  }
  return {v[0], SE3d(SO3d::FromQuaternion(q), Vec3d(v[1], v[2], v[3]))};
}

void RequireLater(const std::optional<double>& previous, double t, const std::string& source,
                  int line) {
  if (previous) RequireIncreasingTimestamp(*previous, t, source, line);
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// "# segment 3" → 3; nullopt for any other comment. A line that starts like a segment line
// but has no integer after it is an error (it would silently merge two segments).
std::optional<int> SegmentLine(const std::string& line, const std::string& source, int number) {
  std::string_view rest = Trim(std::string_view(line).substr(1));
  if (!rest.starts_with("segment")) return std::nullopt;
  rest = Trim(rest.substr(7));
  int id = 0;
  const auto [end, error] = std::from_chars(rest.data(), rest.data() + rest.size(), id);
  if (rest.empty() || error != std::errc() || end != rest.data() + rest.size()) {
    throw InputError(source, number, "expected '# segment <integer>', got '" + line + "'");
  }
  return id;
}

// The shortest decimal that reads back as `t`.
std::string FormatTimestamp(double t) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), t);
  return std::string(buffer, result.ptr);
}

void AppendPoseLine(const TimedPose& pose, std::ostringstream* out) {
  const Vec3d& t = pose.world_from_cam.translation();
  const Eigen::Quaterniond& q = pose.world_from_cam.unit_quaternion();
  char line[256];
  std::snprintf(line, sizeof(line), " %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", t.x(), t.y(), t.z(),
                q.x(), q.y(), q.z(), q.w());
  *out << FormatTimestamp(pose.timestamp) << line;
}

}  // namespace

std::vector<TimedPose> ParseTumTrajectory(const std::string& text, const std::string& source) {
  std::vector<TimedPose> poses;
  for (const TextLine& line : SplitDataLines(text)) {
    const TimedPose pose = ParsePoseLine(line, source);
    RequireLater(poses.empty() ? std::nullopt : std::optional<double>(poses.back().timestamp),
                 pose.timestamp, source, line.number);
    poses.push_back(pose);
  }
  return poses;
}

std::vector<TimedPose> ReadTumTrajectory(const std::filesystem::path& path) {
  return ParseTumTrajectory(ReadTextFile(path), path.string());
}

std::string FormatTumTrajectory(const std::vector<TimedPose>& poses,
                                const std::string& header_comment) {
  std::ostringstream out;
  if (!header_comment.empty()) out << "# " << header_comment << "\n";
  for (const TimedPose& pose : poses) AppendPoseLine(pose, &out);
  return out.str();
}

void WriteTumTrajectory(const std::filesystem::path& path, const std::vector<TimedPose>& poses,
                        const std::string& header_comment) {
  WriteTextFileAtomic(path, FormatTumTrajectory(poses, header_comment));
}

int SegmentedTrajectory::size() const {
  int n = 0;
  for (const TrajectorySegment& s : segments) n += static_cast<int>(s.poses.size());
  return n;
}

std::vector<TimedPose> SegmentedTrajectory::AllPoses() const {
  std::vector<TimedPose> poses;
  for (const TrajectorySegment& s : segments) {
    poses.insert(poses.end(), s.poses.begin(), s.poses.end());
  }
  return poses;
}

SegmentedTrajectory ParseSegmentedTrajectory(const std::string& text, const std::string& source) {
  SegmentedTrajectory trajectory;
  trajectory.source = source;
  std::istringstream in(text);
  std::string raw;
  int number = 0;
  std::optional<double> previous;
  while (std::getline(in, raw)) {
    ++number;
    const std::string line(Trim(raw));
    if (line.empty()) continue;
    if (line.front() == '#') {
      if (const std::optional<int> id = SegmentLine(line, source, number)) {
        trajectory.segments.push_back({*id, {}});
      }
      continue;
    }
    if (trajectory.segments.empty()) trajectory.segments.push_back({0, {}});
    const TimedPose pose = ParsePoseLine({number, line}, source);
    RequireLater(previous, pose.timestamp, source, number);
    previous = pose.timestamp;
    trajectory.segments.back().poses.push_back(pose);
  }
  std::erase_if(trajectory.segments, [](const TrajectorySegment& s) { return s.poses.empty(); });
  if (trajectory.segments.empty()) throw InputError(source, "the trajectory has no poses");
  return trajectory;
}

SegmentedTrajectory ReadSegmentedTrajectory(const std::filesystem::path& path) {
  const std::string text = ReadTextFile(path);
  const std::vector<TextLine> lines = SplitDataLines(text);
  if (!lines.empty() && lines.front().text.find(',') != std::string::npos) {
    SegmentedTrajectory trajectory;
    trajectory.source = path.string();
    trajectory.segments.push_back({0, ReadGroundTruthFile(path)});
    return trajectory;
  }
  return ParseSegmentedTrajectory(text, path.string());
}

std::string FormatSegmentedTrajectory(const SegmentedTrajectory& trajectory,
                                      const std::string& header_comment) {
  std::ostringstream out;
  if (!header_comment.empty()) out << "# " << header_comment << "\n";
  for (const TrajectorySegment& segment : trajectory.segments) {
    out << "# segment " << segment.id << "\n";
    for (const TimedPose& pose : segment.poses) AppendPoseLine(pose, &out);
  }
  return out.str();
}

}  // namespace mgso::io
