#include "mgso/eval/frame_exposure.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "mgso/util/error.h"
#include "mgso/util/file_read.h"

namespace mgso::eval {

std::string FormatExposures(const std::vector<FrameExposure>& exposures) {
  std::string text = "# timestamp gain offset (frame = gain * map colour + offset)\n";
  char buffer[64];
  for (const FrameExposure& e : exposures) {
    for (const double value : {e.timestamp, static_cast<double>(e.exposure.gain),
                               static_cast<double>(e.exposure.offset)}) {
      const auto end = std::to_chars(buffer, buffer + sizeof(buffer), value).ptr;
      text.append(buffer, end);
      text.push_back(' ');
    }
    text.back() = '\n';
  }
  return text;
}

std::vector<FrameExposure> ReadExposures(const std::filesystem::path& path) {
  std::istringstream in(ReadFileChecked(path, kMaxTextFileBytes));
  std::vector<FrameExposure> exposures;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    double t = 0.0, gain = 0.0, offset = 0.0;
    std::string extra;
    if (!(words >> t >> gain >> offset) || (words >> extra) || !std::isfinite(t) || !(gain > 0.0) ||
        !std::isfinite(gain) || !std::isfinite(offset)) {
      throw InputError(path.string(), number,
                       "expected 'timestamp gain offset' with a positive gain");
    }
    if (!exposures.empty() && !(t > exposures.back().timestamp)) {
      throw InputError(path.string(), number, "timestamps must increase");
    }
    exposures.push_back({t, {static_cast<float>(gain), static_cast<float>(offset)}});
  }
  return exposures;
}

}  // namespace mgso::eval
