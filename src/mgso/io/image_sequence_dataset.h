#pragma once
// The Dataset of every folder format (TUM RGB-D, EuRoC, Replica, DSO): a list of image files
// with timestamps and what was associated with them, built by each format's reader, read
// lazily one frame at a time.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mgso/image/image_io.h"
#include "mgso/io/dataset.h"

namespace mgso::io {

// One frame as the dataset's files list it.
struct ImageEntry {
  double timestamp = 0.0;  // seconds, strictly increasing along the list
  std::string image;       // the image to read: a path, or an archive member for the loader
  std::optional<double> exposure_ms;
  std::optional<SE3d> world_from_cam;
  std::filesystem::path depth;  // 16-bit depth image; empty when none is associated
};

// One entry per image file, in order, with its timestamp and associated pose (the three
// lists have the same length).
std::vector<ImageEntry> ImageEntries(const std::vector<std::filesystem::path>& images,
                                     const std::vector<double>& timestamps,
                                     const std::vector<std::optional<SE3d>>& poses);

class ImageSequenceDataset : public Dataset {
 public:
  // Decodes entry.image (by default ReadImageRgb of the path) and fills *info.
  using ImageLoader = std::function<ImageRgb8(const ImageEntry& entry, ReadImageInfo* info)>;

  // Reads the first image to learn whether the sequence is grayscale (and so fails early on
  // an unreadable or wrong-sized first image). info.depth_scale must be set when an entry
  // has a depth image. An empty loader reads files.
  ImageSequenceDataset(SequenceInfo info, std::vector<ImageEntry> entries,
                       std::vector<TimedPose> ground_truth, ImageLoader loader = {});

  const SequenceInfo& info() const override { return info_; }
  std::optional<int> size() const override { return static_cast<int>(entries_.size()); }
  // Throws InputError naming the image for an unreadable image or one whose size is not the
  // calibration's input size.
  Frame ReadFrame(int index) override;
  std::optional<FrameMetadata> PeekFrame(int index) const override;
  const std::vector<TimedPose>& ground_truth() const override { return ground_truth_; }
  // Depth in metres (raw / depth_scale; raw 0 means unknown and stays 0).
  std::optional<ImageF> ReadDepth(int index) override;

 private:
  ImageRgb8 LoadChecked(const ImageEntry& entry, ReadImageInfo* info) const;
  const ImageEntry& Entry(int index) const;

  SequenceInfo info_;
  std::vector<ImageEntry> entries_;
  std::vector<TimedPose> ground_truth_;
  ImageLoader loader_;
};

}  // namespace mgso::io
