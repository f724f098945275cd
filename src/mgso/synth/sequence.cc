#include "mgso/synth/sequence.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "mgso/synth/byte_stream.h"
#include "mgso/synth/random.h"
#include "mgso/synth/render_cache.h"
#include "mgso/synth/scene_library.h"
#include "mgso/util/error.h"
#include "mgso/util/options.h"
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

constexpr std::uint32_t kRadianceMagic = 0x4452474dU;  // "MGRD"

// Everything a rendered view depends on besides its pose: the scene (name, seed, quality),
// the camera and the render options.
std::uint64_t ViewKey(const SynthOptions& options, const PinholeCamera& camera) {
  std::string text = options.scene + "\n" + std::to_string(options.seed) + "\n";
  for (const auto& [key, value] : FlattenOptions(options.quality)) text += key + "=" + value + "\n";
  for (const auto& [key, value] : FlattenOptions(options.render)) text += key + "=" + value + "\n";
  ByteWriter intrinsics;
  intrinsics.Value(camera.fx);
  intrinsics.Value(camera.fy);
  intrinsics.Value(camera.cx);
  intrinsics.Value(camera.cy);
  intrinsics.Value(camera.width);
  intrinsics.Value(camera.height);
  return HashBytes(intrinsics.bytes(), HashBytes(text));
}

std::uint64_t PoseKey(std::uint64_t view_key, const SE3d& world_from_cam) {
  const Eigen::Matrix<double, 3, 4> m = world_from_cam.matrix3x4();
  const std::string_view bytes(reinterpret_cast<const char*>(m.data()), sizeof(double) * 12);
  return HashBytes(bytes, view_key);
}

std::string WriteRadiance(const RadianceFrame& frame) {
  ByteWriter out;
  out.Value(kRadianceMagic);
  out.Value(frame.radiance.width());
  out.Value(frame.radiance.height());
  out.Array(frame.radiance.data(), frame.radiance.num_values());
  out.Array(frame.depth.data(), frame.depth.num_values());
  return out.Take();
}

std::optional<RadianceFrame> ReadRadiance(const std::string& bytes, int width, int height) {
  ByteReader in(bytes);
  std::uint32_t magic = 0;
  int w = 0;
  int h = 0;
  std::vector<float> radiance;
  std::vector<float> depth;
  if (!in.Value(&magic) || magic != kRadianceMagic || !in.Value(&w) || !in.Value(&h) ||
      w != width || h != height || !in.Array(&radiance) || !in.Array(&depth) || !in.at_end()) {
    return std::nullopt;
  }
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (radiance.size() != pixels * 3 || depth.size() != pixels) return std::nullopt;
  RadianceFrame frame{ImageRgbF(width, height), ImageF(width, height)};
  std::copy(radiance.begin(), radiance.end(), frame.radiance.data());
  std::copy(depth.begin(), depth.end(), frame.depth.data());
  return frame;
}

}  // namespace

SequenceGenerator::SequenceGenerator(const SynthOptions& options,
                                     std::shared_ptr<const RenderCache> cache)
    : options_(options.Resolved()), camera_(options_.Camera()), cache_(std::move(cache)) {
  options_.Validate();
  pool_ = std::make_unique<ThreadPool>(options_.threads);
  const auto seed = static_cast<std::uint64_t>(options_.seed);
  scene_ = std::make_unique<Scene>(MakeScene(options_.scene, HashCombine(seed, kSceneStream),
                                             options_.quality, pool_.get(), cache_.get()));
  trajectory_ = MakeLoopTrajectory(*scene_, options_.trajectory, options_.duration_s(),
                                   HashCombine(seed, kTrajectoryStream));
  renderer_ = std::make_unique<Renderer>(*scene_, camera_, options_.render, options_.threads);
  photometric_ = std::make_unique<PhotometricCamera>(
      options_.photometric, camera_.width, camera_.height, camera_.cx, camera_.cy,
      options_.duration_s(), HashCombine(seed, kPhotometricStream));
  if (cache_ != nullptr) view_key_ = ViewKey(options_, camera_);
  ground_truth_.reserve(static_cast<std::size_t>(options_.frames));
  for (int i = 0; i < options_.frames; ++i) {
    const double t = i / options_.fps;
    ground_truth_.push_back(
        {RoundToMicroseconds(options_.start_time + t), trajectory_.WorldFromCam(t)});
  }
}

SequenceGenerator::~SequenceGenerator() = default;

RadianceFrame SequenceGenerator::RenderRadiance(const SE3d& world_from_cam) const {
  if (cache_ == nullptr) return renderer_->RenderRadiance(world_from_cam);
  const std::uint64_t key = PoseKey(view_key_, world_from_cam);
  if (const std::optional<std::string> bytes = cache_->Load("view", key)) {
    if (std::optional<RadianceFrame> frame = ReadRadiance(*bytes, camera_.width, camera_.height))
      return std::move(*frame);
  }
  RadianceFrame frame = renderer_->RenderRadiance(world_from_cam);
  cache_->Store("view", key, WriteRadiance(frame));
  return frame;
}

RenderedFrame SequenceGenerator::RenderClean(const SE3d& world_from_cam) const {
  RadianceFrame radiance = RenderRadiance(world_from_cam);
  return {RadianceToRgb8(radiance.radiance), std::move(radiance.depth)};
}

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
    RadianceFrame radiance = RenderRadiance(frame.world_from_cam);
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
    RadianceFrame sub = RenderRadiance(trajectory_.WorldFromCam(ts));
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
