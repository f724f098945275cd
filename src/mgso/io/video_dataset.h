#pragma once
// Streams: a video file (any container and codec OpenCV's videoio reads) and a live camera.
// Both need a calibration (DatasetOptions::calibration, or intrinsics / fov_deg in pixels of
// the stream's frames) and are read in order only.

#include <filesystem>
#include <memory>
#include <string>

#include "mgso/io/dataset.h"
#include "mgso/io/dataset_options.h"

namespace mgso::io {

// Frames are timestamped with the container's presentation time (CAP_PROP_POS_MSEC) while it
// increases, else one period (1 / fps) after the previous frame; with DatasetOptions::fps
// set, frame i is at i / fps (the user's rate overrides the container's). size() is the container's
// frame count when it reports one. ReadFrame(0) after later frames reopens the file; any
// other out-of-order read is an InputError. Throws InputError(path, ...) when the file cannot
// be opened or no calibration is given.
std::unique_ptr<Dataset> OpenVideoDataset(const std::filesystem::path& path,
                                          const DatasetOptions& options);

// `device` is a camera index ("0") or a device path ("/dev/video0"). Timestamps are seconds
// of the steady clock since the camera was opened; size() is nullopt. The camera is asked for
// the calibration's input size, and frames of another size are an InputError.
std::unique_ptr<Dataset> OpenCameraDataset(const std::string& device,
                                           const DatasetOptions& options);

}  // namespace mgso::io
