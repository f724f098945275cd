#include "mgso/io/image_sequence_dataset.h"

#include <utility>

#include "mgso/util/error.h"

namespace mgso::io {

std::vector<ImageEntry> ImageEntries(const std::vector<std::filesystem::path>& images,
                                     const std::vector<double>& timestamps,
                                     const std::vector<std::optional<SE3d>>& poses) {
  MGSO_CHECK(timestamps.size() == images.size() && poses.size() == images.size(),
             "one timestamp and one pose (or none) per image");
  std::vector<ImageEntry> entries;
  entries.reserve(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    ImageEntry entry;
    entry.timestamp = timestamps[i];
    entry.image = images[i].string();
    entry.world_from_cam = poses[i];
    entries.push_back(std::move(entry));
  }
  return entries;
}

ImageSequenceDataset::ImageSequenceDataset(SequenceInfo info, std::vector<ImageEntry> entries,
                                           std::vector<TimedPose> ground_truth, ImageLoader loader)
    : info_(std::move(info)),
      entries_(std::move(entries)),
      ground_truth_(std::move(ground_truth)),
      loader_(std::move(loader)) {
  MGSO_CHECK(!entries_.empty(), "readers reject empty sequences with a message");
  for (std::size_t i = 1; i < entries_.size(); ++i) {
    MGSO_CHECK(entries_[i].timestamp > entries_[i - 1].timestamp,
               "readers check timestamps; entry " << i << " does not increase");
  }
  if (!loader_) {
    loader_ = [](const ImageEntry& entry, ReadImageInfo* read_info) {
      return ReadImageRgb(entry.image, read_info);
    };
  }
  ReadImageInfo first;
  LoadChecked(entries_.front(), &first);
  info_.grayscale = first.source_channels == 1;
}

const ImageEntry& ImageSequenceDataset::Entry(int index) const {
  MGSO_CHECK(index >= 0 && index < static_cast<int>(entries_.size()),
             "frame " << index << " outside [0, " << entries_.size() << ")");
  return entries_[static_cast<std::size_t>(index)];
}

ImageRgb8 ImageSequenceDataset::LoadChecked(const ImageEntry& entry, ReadImageInfo* info) const {
  ImageRgb8 rgb = loader_(entry, info);
  const Camera& camera = info_.calibration.input;
  if (!rgb.SameSize(camera.width, camera.height)) {
    throw InputError(entry.image, "image is " + std::to_string(rgb.width()) + "x" +
                                      std::to_string(rgb.height()) + " but the calibration (" +
                                      info_.calibration_source + ") is for " +
                                      std::to_string(camera.width) + "x" +
                                      std::to_string(camera.height));
  }
  return rgb;
}

Frame ImageSequenceDataset::ReadFrame(int index) {
  const ImageEntry& entry = Entry(index);
  Frame frame;
  frame.index = index;
  frame.timestamp = entry.timestamp;
  frame.rgb = LoadChecked(entry, nullptr);
  frame.exposure_ms = entry.exposure_ms;
  frame.world_from_cam = entry.world_from_cam;
  frame.source = entry.image;
  return frame;
}

std::optional<FrameMetadata> ImageSequenceDataset::PeekFrame(int index) const {
  const ImageEntry& entry = Entry(index);
  FrameMetadata metadata;
  metadata.index = index;
  metadata.timestamp = entry.timestamp;
  metadata.exposure_ms = entry.exposure_ms;
  metadata.world_from_cam = entry.world_from_cam;
  metadata.source = entry.image;
  metadata.has_depth = !entry.depth.empty();
  return metadata;
}

std::optional<ImageF> ImageSequenceDataset::ReadDepth(int index) {
  const ImageEntry& entry = Entry(index);
  if (entry.depth.empty()) return std::nullopt;
  MGSO_CHECK(info_.depth_scale.has_value() && *info_.depth_scale > 0,
             "a reader listed depth images without a scale");
  const ImageU16 raw = ReadImageU16(entry.depth);
  const Camera& camera = info_.calibration.input;
  if (!raw.SameSize(camera.width, camera.height)) {
    throw InputError(entry.depth.string(),
                     "depth image is " + std::to_string(raw.width()) + "x" +
                         std::to_string(raw.height()) + " but the colour images are " +
                         std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
  ImageF depth(raw.width(), raw.height());
  const float inverse_scale = static_cast<float>(1.0 / *info_.depth_scale);
  for (std::size_t i = 0; i < raw.num_values(); ++i) {
    depth.data()[i] = static_cast<float>(raw.data()[i]) * inverse_scale;
  }
  return depth;
}

}  // namespace mgso::io
