#pragma once
// The files of the EuRoC MAV (ASL) dataset format:
//   mav0/cam0/sensor.yaml   OpenCV-style YAML: resolution, intrinsics, distortion, T_BS, rate
//   mav0/*/data.csv         CSV with a '#' header; the first column is a timestamp in ns
// Pose CSVs (state_groundtruth_estimate0/data.csv, and cam0 ground-truth files such as
// V101_GT_left_cam_*.txt) start with `timestamp_ns, p_x, p_y, p_z, q_w, q_x, q_y, q_z`:
// the pose of a sensor S in the world R, i.e. world_from_S.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mgso/camera/camera_models.h"
#include "mgso/geometry/se3.h"
#include "mgso/io/dataset.h"

namespace mgso::io {

struct EurocCameraSensor {
  Camera camera;                  // RadTan (k3 = 0 unless a 5th coefficient is given) or
                                  // EquiDistant, at `resolution`
  SE3d body_from_cam;             // T_BS: p_body = T_BS · p_cam
  std::optional<double> rate_hz;  // frame rate, when given
};

// Reads a camera sensor.yaml (its "%YAML:1.0" first line, which yaml-cpp rejects, is
// skipped). Throws InputError(path, line, problem) for a missing or malformed field, an
// unsupported camera or distortion model, or a T_BS that is not a rigid transform.
EurocCameraSensor ReadEurocCameraSensor(const std::filesystem::path& path);

// T_BS of any EuRoC sensor.yaml (the sensor's pose in the body frame).
SE3d ReadEurocSensorExtrinsics(const std::filesystem::path& path);

// world_from_S for every row of a pose CSV (at least 8 columns; extra columns are ignored),
// timestamps in seconds. Throws InputError(source, line, problem) for a malformed row, a
// zero quaternion or timestamps that do not increase.
std::vector<TimedPose> ParseEurocPoseCsv(const std::string& text, const std::string& source);
std::vector<TimedPose> ReadEurocPoseCsv(const std::filesystem::path& path);

// A timestamp in nanoseconds: an integer, optionally with a fractional part
// ("1403715274312143104.0000000000", as some ground-truth files write it; the fraction is
// rounded to whole nanoseconds). Parsed as an integer because a double cannot hold 19
// digits.
std::int64_t ParseNanoseconds(std::string_view token, const std::string& source, int line);
// Seconds with the whole seconds and the fraction converted separately, so that the only
// rounding is the final sum's (~0.2 µs at 1.4e9 s).
double NanosecondsToSeconds(std::int64_t nanoseconds);

}  // namespace mgso::io
