#include "mgso/synth/synthetic_dataset.h"

#include "mgso/image/convert.h"

namespace mgso::synth {
namespace {

ImageF ToFloatVignette(const ImageU16& image) {
  ImageF out(image.width(), image.height());
  for (std::size_t i = 0; i < image.num_values(); ++i) out.data()[i] = image.data()[i];
  return out;
}

}  // namespace

SyntheticDataset::SyntheticDataset(const SynthOptions& options,
                                   std::shared_ptr<const RenderCache> cache)
    : generator_(options, std::move(cache)) {
  const SynthOptions& o = generator_.options();
  const PinholeCamera& k = generator_.camera();
  info_.format = "synthetic";
  info_.name = o.scene + "-seed" + std::to_string(o.seed);
  info_.calibration.input.model =
      PinholeModel<double>(PinholeModel<double>::ParamsVector(k.fx, k.fy, k.cx, k.cy));
  info_.calibration.input.width = k.width;
  info_.calibration.input.height = k.height;
  info_.calibration.output = UndistortSpec::None(k.width, k.height);
  info_.calibration_source = "synthetic camera";
  info_.fps = o.fps;
  info_.depth_scale = 5000.0;
  const PhotometricOptions& p = o.photometric;
  if (p.response || p.vignette) {
    info_.photometric = PhotometricCalibration::FromValues(
        p.response ? [&] {
          const std::vector<double> g = generator_.photometric().InverseResponse();
          return std::vector<float>(g.begin(), g.end());
        }()
                   : std::vector<float>{},
        p.vignette ? ToFloatVignette(generator_.photometric().VignetteImage()) : ImageF(),
        "synthetic camera");
  }
}

io::Frame SyntheticDataset::ReadFrame(int index) {
  if (index != cached_index_) {
    cached_ = generator_.RenderFrame(index);
    cached_index_ = index;
  }
  io::Frame frame;
  frame.index = index;
  frame.timestamp = cached_.timestamp;
  frame.rgb = cached_.rgb;
  if (generator_.options().photometric.exposure_changes) frame.exposure_ms = cached_.exposure_ms;
  frame.world_from_cam = cached_.world_from_cam;
  frame.source = info_.name + " frame " + std::to_string(index);
  return frame;
}

std::optional<ImageF> SyntheticDataset::ReadDepth(int index) {
  if (index != cached_index_) {
    cached_ = generator_.RenderFrame(index);
    cached_index_ = index;
  }
  return cached_.depth;
}

std::optional<io::FrameMetadata> SyntheticDataset::PeekFrame(int index) const {
  io::FrameMetadata m;
  m.index = index;
  m.timestamp = generator_.ground_truth()[index].timestamp;
  m.world_from_cam = generator_.ground_truth()[index].world_from_cam;
  if (generator_.options().photometric.exposure_changes)
    m.exposure_ms = generator_.ExposureMs(index);
  m.source = info_.name;
  m.has_depth = true;
  return m;
}

}  // namespace mgso::synth
