#include "mgso/io/euroc_files.h"

#include <charconv>
#include <cmath>
#include <limits>

#include <yaml-cpp/yaml.h>

#include "mgso/camera/camera_limits.h"
#include "mgso/geometry/quaternion.h"
#include "mgso/io/config.h"
#include "mgso/io/dataset_files.h"
#include "mgso/io/text_lines.h"
#include "mgso/util/error.h"

namespace mgso::io {
namespace {

constexpr std::int64_t kNanosecondsPerSecond = 1'000'000'000;
// T_BS is written with ~12 digits; a rotation block further than this from orthonormal (or a
// bottom row other than 0 0 0 1) is not a rigid transform but a wrong matrix.
constexpr double kRigidTolerance = 1e-4;

// A sensor.yaml loaded with yaml-cpp, reporting problems at the file's own line numbers.
class SensorYaml {
 public:
  explicit SensorYaml(const std::filesystem::path& path) : source_(path.string()) {
    std::string text = ReadTextFile(path, kMaxSettingsFileBytes);
    // OpenCV writes "%YAML:1.0", which is not a valid YAML directive; drop that line.
    if (text.rfind("%YAML", 0) == 0) {
      const auto end = text.find('\n');
      text = end == std::string::npos ? std::string() : text.substr(end + 1);
      line_offset_ = 1;
    }
    try {
      root_ = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw InputError(source_, e.mark.line + 1 + line_offset_, "malformed YAML: " + e.msg);
    }
    if (!root_.IsMap()) throw InputError(source_, "expected a YAML map of sensor fields");
  }

  const std::string& source() const { return source_; }
  bool Has(const std::string& key) const { return static_cast<bool>(root_[key]); }

  YAML::Node Get(const std::string& key) const {
    const YAML::Node node = root_[key];
    if (!node) throw InputError(source_, "missing field '" + key + "'");
    return node;
  }
  int Line(const YAML::Node& node) const { return node.Mark().line + 1 + line_offset_; }

  std::string Text(const std::string& key) const {
    const YAML::Node node = Get(key);
    if (!node.IsScalar()) throw InputError(source_, Line(node), "'" + key + "' must be a value");
    return node.Scalar();
  }

  double Number(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) throw InputError(source_, Line(node), what + " must be a number");
    return ParseNumber(node.Scalar(), source_, Line(node));
  }

  // A list of numbers with one of the allowed lengths.
  std::vector<double> Numbers(const YAML::Node& node, const std::string& what,
                              std::initializer_list<std::size_t> sizes) const {
    if (!node.IsSequence()) throw InputError(source_, Line(node), what + " must be a list");
    std::vector<double> values;
    for (const YAML::Node& element : node) values.push_back(Number(element, what));
    bool ok = false;
    std::string expected;
    for (std::size_t size : sizes) {
      ok = ok || values.size() == size;
      expected += (expected.empty() ? "" : " or ") + std::to_string(size);
    }
    if (!ok) {
      throw InputError(
          source_, Line(node),
          what + " must have " + expected + " values, got " + std::to_string(values.size()));
    }
    return values;
  }

  SE3d Extrinsics() const {
    const YAML::Node t_bs = Get("T_BS");
    const YAML::Node data = t_bs.IsMap() ? t_bs["data"] : YAML::Node();
    if (!data) throw InputError(source_, Line(t_bs), "T_BS needs a 'data:' list of 16 values");
    const std::vector<double> v = Numbers(data, "T_BS data", {16});
    const Mat4d m = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
    const Mat3d rotation = m.topLeftCorner<3, 3>();
    const double orthonormality = (rotation.transpose() * rotation - Mat3d::Identity()).norm();
    const double bottom = (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm();
    if (!(orthonormality < kRigidTolerance) || !(rotation.determinant() > 0) ||
        !(bottom < kRigidTolerance)) {
      throw InputError(source_, Line(data),
                       "T_BS is not a rigid transform (its rotation block must be orthonormal "
                       "with determinant +1 and its last row 0 0 0 1)");
    }
    return SE3d::FromMatrix(m);
  }

 private:
  std::string source_;
  int line_offset_ = 0;
  YAML::Node root_;
};

}  // namespace

EurocCameraSensor ReadEurocCameraSensor(const std::filesystem::path& path) {
  const SensorYaml yaml(path);
  const std::string& source = yaml.source();
  EurocCameraSensor sensor;

  const YAML::Node resolution = yaml.Get("resolution");
  const std::vector<double> size = yaml.Numbers(resolution, "resolution", {2});
  if (!(size[0] >= 1 && size[1] >= 1 && size[0] == std::floor(size[0]) &&
        size[1] == std::floor(size[1]) && size[0] < 1e6 && size[1] < 1e6)) {
    throw InputError(source, yaml.Line(resolution),
                     "resolution must be two positive integers 'width, height'");
  }
  if (const std::optional<std::string> problem =
          ImageSizeProblem(static_cast<long long>(size[0]), static_cast<long long>(size[1]))) {
    throw InputError(source, yaml.Line(resolution), *problem);
  }
  sensor.camera.width = static_cast<int>(size[0]);
  sensor.camera.height = static_cast<int>(size[1]);

  if (yaml.Has("camera_model") && yaml.Text("camera_model") != "pinhole") {
    throw InputError(source, yaml.Line(yaml.Get("camera_model")),
                     "camera_model '" + yaml.Text("camera_model") +
                         "' is not supported (only 'pinhole', with a radial-tangential or "
                         "equidistant distortion)");
  }
  const YAML::Node intrinsics_node = yaml.Get("intrinsics");
  std::vector<double> params = yaml.Numbers(intrinsics_node, "intrinsics (fu, fv, cu, cv)", {4});
  if (!(params[0] > 0 && params[1] > 0)) {
    throw InputError(source, yaml.Line(intrinsics_node), "focal lengths must be positive");
  }
  if (const std::optional<std::string> problem =
          FocalLengthProblem(params[0], params[1], sensor.camera.width, sensor.camera.height)) {
    throw InputError(source, yaml.Line(intrinsics_node), *problem);
  }

  const std::string distortion =
      yaml.Has("distortion_model") ? yaml.Text("distortion_model") : "radial-tangential";
  const YAML::Node coefficients = yaml.Get("distortion_coefficients");
  std::string model_name;
  if (distortion == "radial-tangential" || distortion == "radtan") {
    // k1 k2 p1 p2 [k3], OpenCV's order.
    const auto d = yaml.Numbers(coefficients,
                                "radial-tangential distortion_coefficients "
                                "(k1, k2, p1, p2[, k3])",
                                {4, 5});
    params.insert(params.end(), d.begin(), d.end());
    if (d.size() == 4) params.push_back(0.0);
    model_name = RadTanModel<double>::kName;
  } else if (distortion == "equidistant" || distortion == "equi") {
    const auto d = yaml.Numbers(coefficients, "equidistant distortion_coefficients (k1..k4)", {4});
    params.insert(params.end(), d.begin(), d.end());
    model_name = EquidistantModel<double>::kName;
  } else {
    throw InputError(source, yaml.Line(yaml.Get("distortion_model")),
                     "distortion_model '" + distortion +
                         "' is not supported; expected radial-tangential or equidistant");
  }
  const std::optional<CameraModel> model = MakeCameraModel(model_name, params);
  MGSO_CHECK(model.has_value(), "no " << model_name << " with " << params.size() << " params");
  sensor.camera.model = *model;

  sensor.body_from_cam = yaml.Extrinsics();
  if (yaml.Has("rate_hz")) {
    const YAML::Node rate = yaml.Get("rate_hz");
    const double hz = yaml.Number(rate, "rate_hz");
    if (!(hz > 0)) throw InputError(source, yaml.Line(rate), "rate_hz must be positive");
    sensor.rate_hz = hz;
  }
  return sensor;
}

SE3d ReadEurocSensorExtrinsics(const std::filesystem::path& path) {
  return SensorYaml(path).Extrinsics();
}

std::int64_t ParseNanoseconds(std::string_view token, const std::string& source, int line) {
  const auto fail = [&]() -> std::int64_t {
    throw InputError(source, line,
                     "'" + std::string(token) + "' is not a timestamp in nanoseconds");
  };
  const std::size_t dot = token.find('.');
  const std::string_view whole = token.substr(0, dot);
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(whole.data(), whole.data() + whole.size(), value);
  if (whole.empty() || error != std::errc() || end != whole.data() + whole.size()) return fail();
  if (dot != std::string_view::npos) {
    const std::string_view fraction = token.substr(dot + 1);
    for (char c : fraction) {
      if (c < '0' || c > '9') return fail();
    }
    if (!fraction.empty() && fraction[0] >= '5') {
      if (value == std::numeric_limits<std::int64_t>::max() ||
          value == std::numeric_limits<std::int64_t>::min()) {
        return fail();
      }
      value += value < 0 ? -1 : 1;
    }
  }
  return value;
}

double NanosecondsToSeconds(std::int64_t nanoseconds) {
  const std::int64_t whole_seconds = nanoseconds / kNanosecondsPerSecond;
  const std::int64_t fraction_ns = nanoseconds % kNanosecondsPerSecond;
  return static_cast<double>(whole_seconds) + static_cast<double>(fraction_ns) * 1e-9;
}

std::vector<TimedPose> ParseEurocPoseCsv(const std::string& text, const std::string& source) {
  std::vector<TimedPose> poses;
  std::int64_t previous_ns = 0;
  for (const TextLine& line : SplitDataLines(text)) {
    const std::vector<std::string> tokens = SplitTokens(line.text, /*comma_separated=*/true);
    if (tokens.size() < 8) {
      throw InputError(source, line.number,
                       "expected at least 8 comma-separated values "
                       "'timestamp_ns,x,y,z,qw,qx,qy,qz', got " +
                           std::to_string(tokens.size()));
    }
    const std::int64_t ns = ParseNanoseconds(tokens[0], source, line.number);
    double v[7];
    for (std::size_t i = 0; i < 7; ++i) v[i] = ParseNumber(tokens[i + 1], source, line.number);
    RequirePlausiblePosition(v[0], v[1], v[2], source, line.number);
    if (!poses.empty() && ns <= previous_ns) {
      throw InputError(source, line.number,
                       ns == previous_ns ? "timestamp repeats the previous line's"
                                         : "timestamp goes back in time from the previous line's");
    }
    Quatd q;
    try {
      q = QuaternionFromWxyz(v[3], v[4], v[5], v[6]);
    } catch (const std::invalid_argument&) {
      throw InputError(source, line.number, "the quaternion (qw qx qy qz) is zero");
    }
    poses.push_back(
        {NanosecondsToSeconds(ns), SE3d(SO3d::FromQuaternion(q), Vec3d(v[0], v[1], v[2]))});
    previous_ns = ns;
  }
  return poses;
}

std::vector<TimedPose> ReadEurocPoseCsv(const std::filesystem::path& path) {
  return ParseEurocPoseCsv(ReadTextFile(path), path.string());
}

}  // namespace mgso::io
