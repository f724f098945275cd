#include "mgso/camera/camera_file.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <vector>

#include "mgso/camera/camera_limits.h"
#include "mgso/util/error.h"
#include "mgso/util/file_read.h"

namespace mgso {
namespace {

constexpr int kNumLines = 4;
constexpr const char* kLineFormats[kNumLines] = {
    "a camera model such as 'RadTan fx fy cx cy k1 k2 p1 p2'", "the input size 'in_w in_h'",
    "'crop', 'none' or output intrinsics 'fx fy cx cy 0'", "the output size 'out_w out_h'"};

std::vector<std::string> Tokenize(const std::string& line) {
  std::vector<std::string> tokens;
  std::istringstream stream(line);
  std::string token;
  while (stream >> token) tokens.push_back(token);
  return tokens;
}

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::optional<double> ParseDouble(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::optional<int> ParseInt(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  int value = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

// Reads the calibration file and reports problems at its lines.
class CameraFileParser {
 public:
  explicit CameraFileParser(std::string path) : path_(std::move(path)) {}

  CameraCalibration Parse() {
    ReadLines();
    CameraCalibration calibration;
    const auto [in_width, in_height] = ParseSize(2);
    calibration.input = ParseModel(in_width, in_height);
    const auto [out_width, out_height] = ParseSize(4);
    calibration.output = ParseOutput(out_width, out_height);
    if (calibration.output.mode == UndistortSpec::Mode::kNone &&
        (out_width != in_width || out_height != in_height)) {
      Fail(4, "output mode 'none' (line 3) needs the output size to equal the input size " +
                  std::to_string(in_width) + "x" + std::to_string(in_height) + ", got " +
                  std::to_string(out_width) + "x" + std::to_string(out_height));
    }
    return calibration;
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& problem) const {
    throw InputError(path_, line, problem);
  }

  void ReadLines() {
    std::istringstream file(ReadFileChecked(path_, kMaxSettingsFileBytes));
    std::string line;
    while (static_cast<int>(lines_.size()) < kNumLines && std::getline(file, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines_.push_back(Tokenize(line));
    }
    for (int i = 0; i < kNumLines; ++i) {
      const int number = i + 1;
      if (i >= static_cast<int>(lines_.size())) {
        Fail(number, std::string("missing line ") + std::to_string(number) + " (the file has " +
                         std::to_string(lines_.size()) + "); expected " + kLineFormats[i]);
      }
      if (lines_[i].empty()) {
        Fail(number, std::string("empty line; expected ") + kLineFormats[i]);
      }
    }
  }

  const std::vector<std::string>& Tokens(int line) const { return lines_[line - 1]; }

  std::vector<double> ParseNumbers(int line, std::size_t first) const {
    const auto& tokens = Tokens(line);
    std::vector<double> values;
    for (std::size_t i = first; i < tokens.size(); ++i) {
      const std::optional<double> value = ParseDouble(tokens[i]);
      if (!value) {
        Fail(line, "'" + tokens[i] + "' (value " + std::to_string(i - first + 1) +
                       ") is not a finite number");
      }
      values.push_back(*value);
    }
    return values;
  }

  std::pair<int, int> ParseSize(int line) const {
    const auto& tokens = Tokens(line);
    const std::string expected = line == 2 ? "'in_w in_h'" : "'out_w out_h'";
    if (tokens.size() != 2) {
      Fail(line, "expected the image size " + expected + " (2 integers), got " +
                     std::to_string(tokens.size()) + " values");
    }
    int size[2];
    for (int i = 0; i < 2; ++i) {
      const std::optional<int> value = ParseInt(tokens[i]);
      if (!value) Fail(line, "'" + tokens[i] + "' is not an integer; expected " + expected);
      if (*value <= 0) {
        Fail(line, "image size " + tokens[0] + "x" + tokens[1] + " must be positive");
      }
      size[i] = *value;
    }
    const std::optional<std::string> problem = ImageSizeProblem(size[0], size[1]);
    if (problem) Fail(line, *problem);
    return {size[0], size[1]};
  }

  // Relative intrinsics (cx < 1 and cy < 1) to absolute ones for a width × height image,
  // then the focal length check.
  void ResolveIntrinsics(int line, int width, int height, double* params) const {
    if (params[2] < 1.0 && params[3] < 1.0) {
      params[0] *= width;
      params[1] *= height;
      params[2] = params[2] * width - 0.5;
      params[3] = params[3] * height - 0.5;
    }
    if (!(params[0] > 0.0 && params[1] > 0.0)) {
      std::ostringstream problem;
      problem << "focal lengths must be positive, got fx=" << params[0] << " fy=" << params[1];
      Fail(line, problem.str());
    }
    const std::optional<std::string> problem =
        FocalLengthProblem(params[0], params[1], width, height);
    if (problem) Fail(line, *problem);
  }

  Camera ParseModel(int width, int height) const {
    constexpr int kLine = 1;
    const auto& tokens = Tokens(kLine);
    const bool named = !ParseDouble(tokens[0]).has_value();
    std::vector<double> params = ParseNumbers(kLine, named ? 1 : 0);
    const std::size_t n = params.size();
    std::string name;
    if (named) {
      const std::string lower = Lower(tokens[0]);
      auto expect = [&](bool ok, const std::string& format) {
        if (!ok) {
          Fail(kLine, "expected '" + format + "' (" + tokens[0] + " takes " +
                          format.substr(format.find(' ') + 1) + "), got " + std::to_string(n) +
                          " values");
        }
      };
      if (lower == "pinhole") {
        expect(n == 5, "Pinhole fx fy cx cy 0");
        if (params[4] != 0.0) Fail(kLine, "the 5th value of a Pinhole model must be 0");
        params.pop_back();
        name = PinholeModel<double>::kName;
      } else if (lower == "fov") {
        expect(n == 5, "FOV fx fy cx cy omega");
        name = FovModel<double>::kName;
      } else if (lower == "radtan") {
        expect(n == 8 || n == 9, "RadTan fx fy cx cy k1 k2 p1 p2 [k3]");
        name = RadTanModel<double>::kName;
      } else if (lower == "equidistant" || lower == "kannalabrandt") {
        expect(n == 8, tokens[0] + " fx fy cx cy k1 k2 k3 k4");
        name = EquidistantModel<double>::kName;
      } else {
        Fail(kLine, "unknown camera model '" + tokens[0] +
                        "'; expected Pinhole, FOV, RadTan, EquiDistant or KannalaBrandt, or 5 "
                        "or 8 numbers without a name");
      }
    } else if (n == 8) {
      name = RadTanModel<double>::kName;
    } else if (n == 5) {
      if (params[4] == 0.0) {
        params.pop_back();
        name = PinholeModel<double>::kName;
      } else {
        name = FovModel<double>::kName;
      }
    } else {
      Fail(kLine,
           "expected 5 numbers 'fx fy cx cy omega' (FOV, Pinhole if omega = 0) or 8 "
           "'fx fy cx cy k1 k2 p1 p2' (RadTan), got " +
               std::to_string(n));
    }
    ResolveIntrinsics(kLine, width, height, params.data());
    if (name == FovModel<double>::kName && !(params[4] >= 0.0 && params[4] < EIGEN_PI)) {
      std::ostringstream problem;
      problem << "FOV omega must lie in [0, pi) radians, got " << params[4];
      Fail(kLine, problem.str());
    }
    std::optional<CameraModel> model = MakeCameraModel(name, params);
    MGSO_CHECK(model.has_value(), "no model " << name << " with " << params.size() << " values");
    return Camera{*model, width, height};
  }

  UndistortSpec ParseOutput(int width, int height) const {
    constexpr int kLine = 3;
    const auto& tokens = Tokens(kLine);
    if (tokens.size() == 1) {
      const std::string mode = Lower(tokens[0]);
      if (mode == "crop") return UndistortSpec::Crop(width, height);
      if (mode == "none") return UndistortSpec::None(width, height);
      if (mode == "full") {
        Fail(kLine,
             "output mode 'full' is not supported (DSO does not implement it either); "
             "use 'crop', 'none' or output intrinsics 'fx fy cx cy 0'");
      }
    }
    if (tokens.size() == 1 && !ParseDouble(tokens[0])) {
      Fail(kLine, "unknown output mode '" + tokens[0] + "'; expected " + kLineFormats[2]);
    }
    std::vector<double> params = ParseNumbers(kLine, 0);
    if (params.size() != 5) {
      Fail(kLine, "expected 'crop', 'none' or 5 numbers 'fx fy cx cy 0', got " +
                      std::to_string(params.size()) + " numbers");
    }
    if (params[4] != 0.0) {
      Fail(kLine,
           "the 5th value of the output intrinsics must be 0 (the output has no "
           "distortion)");
    }
    ResolveIntrinsics(kLine, width, height, params.data());
    return UndistortSpec::Intrinsics(width, height, params[0], params[1], params[2], params[3]);
  }

  std::string path_;
  std::vector<std::vector<std::string>> lines_;
};

std::string FormatNumber(double value) {
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  MGSO_CHECK(error == std::errc(), "cannot format " << value);
  return std::string(buffer, end);
}

// Writes "fx fy cx cy" absolute, or relative to width × height: the preferred form unless
// it would read back as the other one.
void WriteIntrinsics(std::ostream& out, double fx, double fy, double cx, double cy, int width,
                     int height, bool prefer_relative) {
  const double rel_cx = (cx + 0.5) / width;
  const double rel_cy = (cy + 0.5) / height;
  const bool relative_ok = rel_cx < 1.0 && rel_cy < 1.0;
  const bool absolute_ok = !(cx < 1.0 && cy < 1.0);
  const bool relative = prefer_relative ? relative_ok || !absolute_ok : !absolute_ok;
  if (relative) {
    out << FormatNumber(fx / width) << ' ' << FormatNumber(fy / height) << ' '
        << FormatNumber(rel_cx) << ' ' << FormatNumber(rel_cy);
  } else {
    out << FormatNumber(fx) << ' ' << FormatNumber(fy) << ' ' << FormatNumber(cx) << ' '
        << FormatNumber(cy);
  }
}

}  // namespace

CameraCalibration ReadDsoCameraFile(const std::string& path) {
  return CameraFileParser(path).Parse();
}

void WriteDsoCameraFile(const std::string& path, const CameraCalibration& calibration) {
  const Camera& input = calibration.input;
  const UndistortSpec& output = calibration.output;
  const std::vector<double> params = Params(input);
  std::ostringstream text;
  text << ModelName(input) << ' ';
  WriteIntrinsics(text, params[0], params[1], params[2], params[3], input.width, input.height,
                  /*prefer_relative=*/false);
  std::size_t num_params = params.size();
  if (IsPinhole(input)) {
    text << " 0";
  } else if (std::holds_alternative<RadTanModel<double>>(input.model) && params[8] == 0.0) {
    num_params = 8;  // DSO's form.
  }
  for (std::size_t i = 4; i < num_params; ++i) text << ' ' << FormatNumber(params[i]);
  text << '\n' << input.width << ' ' << input.height << '\n';
  switch (output.mode) {
    case UndistortSpec::Mode::kCrop:
      text << "crop";
      break;
    case UndistortSpec::Mode::kNone:
      text << "none";
      break;
    case UndistortSpec::Mode::kIntrinsics:
      WriteIntrinsics(text, output.fx, output.fy, output.cx, output.cy, output.width, output.height,
                      /*prefer_relative=*/true);
      text << " 0";
      break;
  }
  text << '\n' << output.width << ' ' << output.height << '\n';

  std::ofstream file(path);
  if (!file) throw InputError(path, "cannot be opened for writing");
  file << text.str();
  file.close();
  if (!file) throw InputError(path, "could not be written");
}

}  // namespace mgso
