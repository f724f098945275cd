#pragma once
// One entry point for every input: detects the layout of a folder (or a video file) and opens
// it with its reader.

#include <filesystem>
#include <memory>
#include <string>

#include "mgso/io/dataset.h"
#include "mgso/io/dataset_options.h"

namespace mgso::io {

// The format of what lies at `path`, from its contents, tried in this order:
//   a folder with mav0/ (or mav0 itself, holding cam0/)   -> "euroc"
//   a folder with rgb.txt                                 -> "tum"
//   a folder with results/ and traj.txt                   -> "replica"
//   a folder with images/ or images.zip                   -> "dso"
//   a folder with calib.txt and image_0/ .. image_3/      -> "kitti"
//   a folder holding image files                          -> "images"
//   a regular file with a video extension (.mp4, .avi, ...) -> "video"
//   a /dev/video* device                                  -> "camera"
// Throws InputError(path, ...) naming what was looked for when nothing matches, or when the
// path does not exist.
std::string DetectFormat(const std::filesystem::path& path);

// Validates the options, picks the reader (options.format, or DetectFormat for "auto") and
// opens the dataset. For "camera", path is a device index ("0") or path. Bad input is an
// InputError naming the file (and line).
std::unique_ptr<Dataset> OpenDataset(const std::filesystem::path& path,
                                     const DatasetOptions& options = {});

// Throws InputError naming `option` when first_frame lies past the end of a dataset of known
// size, so that a run over no frames is an error rather than an empty output.
void RequireFirstFrameInside(const Dataset& dataset, int first_frame, const std::string& option);

}  // namespace mgso::io
