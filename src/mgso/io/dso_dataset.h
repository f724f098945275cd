#pragma once
// DSO's folder layout (github.com/JakobEngel/dso, as its TUM monoVO sequences and mgso synth
// write it):
//   images/ or images.zip   the frames, in file-name order
//   camera.txt              calibration (mgso/camera/camera_file.h)
//   times.txt               "id timestamp [exposure_ms]" per image, optional
//   pcalib.txt, vignette.png photometric calibration, optional
//   groundtruth.txt         TUM trajectory (world_from_cam), optional; nearest timestamp
//   depth/                  16-bit depth PNGs named as the images (or with their stem and
//                           .png), 5000 per metre unless depth_scale.txt holds another scale
// Without times.txt frame i is at i / fps (DSO uses 0 for all; increasing timestamps are
// needed for association and pacing).

#include <filesystem>
#include <memory>

#include "mgso/io/dataset.h"
#include "mgso/io/dataset_options.h"

namespace mgso::io {

inline constexpr double kDsoDefaultFps = 30.0;
inline constexpr double kDsoDefaultDepthScale = 5000.0;

// The calibration is options.calibration, else camera.txt (required then). Grayscale images
// are accepted (SequenceInfo::grayscale, replicated to RGB). images.zip needs a build with
// libzip.
std::unique_ptr<Dataset> OpenDsoDataset(const std::filesystem::path& folder,
                                        const DatasetOptions& options);

}  // namespace mgso::io
