#pragma once
// The frames' exposures relative to a map's colours, and their file exposure.txt (written
// by `mgso run`, read by `mgso eval render --exposure` and `mgso eval report`). A light
// header: the run's result carries these without the render evaluation's dependencies.

#include <filesystem>
#include <string>
#include <vector>

#include "mgso/splat/view.h"

namespace mgso::eval {

// A frame's exposure relative to the map's colours (frame ≈ gain · render + offset), e.g.
// the odometry's estimate that `mgso run` writes to exposure.txt. A render is compared at
// its frame's exposure: a map trained with exposure compensation holds one reference
// exposure's colours, and the input frames do not.
struct FrameExposure {
  double timestamp = 0.0;
  splat::ColourAffine exposure;
};

// exposure.txt: one line per frame, `timestamp gain offset` (shortest round-trip decimals),
// after a `#` header. Read errors name the file and line.
std::string FormatExposures(const std::vector<FrameExposure>& exposures);
std::vector<FrameExposure> ReadExposures(const std::filesystem::path& path);

}  // namespace mgso::eval
