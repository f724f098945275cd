#include "mgso/odometry/odometry_events.h"

#include <algorithm>

namespace mgso::odometry {

std::array<float, 3> PointColour(const ImageRgb8& rgb, float u, float v) {
  const int x = std::clamp(static_cast<int>(u + 0.5f), 0, rgb.width() - 1);
  const int y = std::clamp(static_cast<int>(v + 0.5f), 0, rgb.height() - 1);
  return {rgb(x, y, 0) / 255.0f, rgb(x, y, 1) / 255.0f, rgb(x, y, 2) / 255.0f};
}

const char* KeyframePointSourceName(KeyframePoint::Source source) {
  switch (source) {
    case KeyframePoint::Source::kActive:
      return "active";
    case KeyframePoint::Source::kMarginalized:
      return "marginalized";
    case KeyframePoint::Source::kExtra:
      return "extra";
    case KeyframePoint::Source::kInterpolated:
      return "interpolated";
  }
  return "unknown";
}

}  // namespace mgso::odometry
