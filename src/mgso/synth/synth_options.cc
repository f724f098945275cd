#include "mgso/synth/synth_options.h"

#include <algorithm>

#include "mgso/synth/scene_library.h"
#include "mgso/util/options.h"
#include "mgso/util/thread_pool.h"

namespace mgso::synth {
namespace {

// The reference camera: 500 px focal length at 640 px width.
constexpr double kFocalPerWidth = 500.0 / 640.0;

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

std::vector<std::string> SequenceFormats() { return {"tum", "dso", "replica", "kitti"}; }

void SynthOptions::Validate() const {
  const auto scenes = SceneNames();
  Require(std::find(scenes.begin(), scenes.end(), scene) != scenes.end(), "scene",
          "unknown scene '" + scene + "' (known: " + JoinNames(scenes) + ")");
  const auto formats = SequenceFormats();
  Require(std::find(formats.begin(), formats.end(), format) != formats.end(), "format",
          "unknown format '" + format + "' (known: " + JoinNames(formats) + ")");
  Require(frames >= 1 && frames <= 1000000, "frames", "must be in [1, 1000000]");
  Require(width >= 16 && width <= 8192, "width", "must be in [16, 8192]");
  Require(height >= 16 && height <= 8192, "height", "must be in [16, 8192]");
  Require(fps >= 0.01 && fps <= 1000.0, "fps", "must be in [0.01, 1000]");
  Require(start_time >= 0.0, "start_time", "must be >= 0");
  Require(threads >= 0 && threads <= kMaxThreads, "threads",
          "must be in [0, " + std::to_string(kMaxThreads) + "]");
  Require(camera.fx >= 0.0 && camera.fy >= 0.0, "camera.fx", "focal lengths must be >= 0");
  quality.Validate();
  render.Validate();
  trajectory.Validate();
  photometric.Validate();
  Camera().Validate("synthetic camera");
}

SynthOptions SynthOptions::Resolved() const {
  SynthOptions out = *this;
  const double f = kFocalPerWidth * width;
  if (out.camera.fx <= 0.0) out.camera.fx = f;
  if (out.camera.fy <= 0.0) out.camera.fy = out.camera.fx;
  if (out.camera.cx < 0.0) out.camera.cx = 0.5 * (width - 1);
  if (out.camera.cy < 0.0) out.camera.cy = 0.5 * (height - 1);
  return out;
}

PinholeCamera SynthOptions::Camera() const {
  const SynthOptions r = Resolved();
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = r.camera.fx;
  c.fy = r.camera.fy;
  c.cx = r.camera.cx;
  c.cy = r.camera.cy;
  return c;
}

}  // namespace mgso::synth
