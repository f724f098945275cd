#include "mgso/synth/sequence.h"

#include <cmath>

#include "mgso/synth/random.h"
#include "mgso/synth/scene_library.h"
#include "mgso/util/error.h"
#include "mgso/util/thread_pool.h"

namespace mgso::synth {
namespace {

// Independent streams of the one seed (see random.h).
constexpr std::uint64_t kSceneStream = 1;
constexpr std::uint64_t kTrajectoryStream = 2;
constexpr std::uint64_t kPhotometricStream = 3;

// Timestamps are written with 6 decimals (TUM style); the in-memory ones are the same
// values, so that every file of a sequence agrees exactly.
double RoundToMicroseconds(double t) { return std::round(t * 1e6) / 1e6; }

}  // namespace

SequenceGenerator::SequenceGenerator(const SynthOptions& options)
    : options_(options.Resolved()), camera_(options_.Camera()) {
  options_.Validate();
  pool_ = std::make_unique<ThreadPool>(options_.threads);
  const auto seed = static_cast<std::uint64_t>(options_.seed);
  scene_ = std::make_unique<Scene>(
      MakeScene(options_.scene, HashCombine(seed, kSceneStream), options_.quality, pool_.get()));
  trajectory_ = MakeLoopTrajectory(*scene_, options_.trajectory, options_.duration_s(),
                                   HashCombine(seed, kTrajectoryStream));
  renderer_ = std::make_unique<Renderer>(*scene_, camera_, options_.render, options_.threads);
  photometric_ = std::make_unique<PhotometricCamera>(
      options_.photometric, camera_.width, camera_.height, camera_.cx, camera_.cy,
      options_.duration_s(), HashCombine(seed, kPhotometricStream));
  ground_truth_.reserve(static_cast<std::size_t>(options_.frames));
  for (int i = 0; i < options_.frames; ++i) {
    const double t = i / options_.fps;
    ground_truth_.push_back(
        {RoundToMicroseconds(options_.start_time + t), trajectory_.WorldFromCam(t)});
  }
}

SequenceGenerator::~SequenceGenerator() = default;

double SequenceGenerator::ExposureMs(int index) const {
  return photometric_->ExposureMs(index / options_.fps);
}

SynthFrame SequenceGenerator::RenderFrame(int index) const {
  if (index < 0 || index >= options_.frames) {
    throw InputError("frame " + std::to_string(index),
                     "out of range [0, " + std::to_string(options_.frames) + ")");
  }
  SynthFrame frame;
  frame.index = index;
  frame.timestamp = ground_truth_[index].timestamp;
  frame.world_from_cam = ground_truth_[index].world_from_cam;
  frame.exposure_ms = ExposureMs(index);
  const double t = index / options_.fps;
  const PhotometricOptions& photometric = options_.photometric;
  if (!photometric.motion_blur) {
    RadianceFrame radiance = renderer_->RenderRadiance(frame.world_from_cam);
    frame.rgb = photometric_->Expose(radiance.radiance, frame.exposure_ms, index);
    frame.depth = std::move(radiance.depth);
    return frame;
  }
  // The shutter is open for the exposure time, centred on the timestamp; sub-frames at the
  // centres of equal slices of it are averaged in radiance, before the response.
  const int m = photometric.motion_blur_samples;
  const double shutter_s = 1e-3 * frame.exposure_ms;
  ImageRgbF sum(camera_.width, camera_.height);
  for (int j = 0; j < m; ++j) {
    const double ts = t + ((j + 0.5) / m - 0.5) * shutter_s;
    RadianceFrame sub = renderer_->RenderRadiance(trajectory_.WorldFromCam(ts));
    float* out = sum.data();
    const float* in = sub.radiance.data();
    for (std::size_t k = 0; k < sum.num_values(); ++k) out[k] += in[k];
    if (2 * j + 1 == m) frame.depth = std::move(sub.depth);  // the middle sub-frame is at t
  }
  const float inv = 1.0f / static_cast<float>(m);
  for (std::size_t k = 0; k < sum.num_values(); ++k) sum.data()[k] *= inv;
  if (frame.depth.empty()) frame.depth = renderer_->RenderDepth(frame.world_from_cam);
  frame.rgb = photometric_->Expose(sum, frame.exposure_ms, index);
  return frame;
}

}  // namespace mgso::synth
