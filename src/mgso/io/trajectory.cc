#include "mgso/io/trajectory.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "mgso/geometry/quaternion.h"
#include "mgso/io/config.h"
#include "mgso/io/text_lines.h"
#include "mgso/util/error.h"

namespace mgso::io {

std::vector<TimedPose> ParseTumTrajectory(const std::string& text, const std::string& source) {
  std::vector<TimedPose> poses;
  for (const TextLine& line : SplitDataLines(text)) {
    const std::vector<double> v = ParseNumbers(line, source);
    if (v.size() != 8) {
      throw InputError(
          source, line.number,
          "expected 8 numbers 'timestamp tx ty tz qx qy qz qw', got " + std::to_string(v.size()));
    }
    Eigen::Quaterniond q;
    try {
      q = NormalizedQuaternion(QuaternionFromXyzw(v[4], v[5], v[6], v[7]));
    } catch (const std::invalid_argument&) {
      throw InputError(source, line.number, "the quaternion is zero or not finite");
    }
    if (!poses.empty() && !(v[0] > poses.back().timestamp)) {
      throw InputError(source, line.number,
                       "timestamps must increase (this one does not follow the previous line's)");
    }
    poses.push_back({v[0], SE3d(SO3d::FromQuaternion(q), Vec3d(v[1], v[2], v[3]))});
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
  char line[256];
  for (const TimedPose& pose : poses) {
    const Vec3d& t = pose.world_from_cam.translation();
    const Eigen::Quaterniond& q = pose.world_from_cam.unit_quaternion();
    std::snprintf(line, sizeof(line), "%.17g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", pose.timestamp,
                  t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    out << line;
  }
  return out.str();
}

void WriteTumTrajectory(const std::filesystem::path& path, const std::vector<TimedPose>& poses,
                        const std::string& header_comment) {
  WriteTextFileAtomic(path, FormatTumTrajectory(poses, header_comment));
}

}  // namespace mgso::io
