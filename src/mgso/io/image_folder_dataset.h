#pragma once
// A plain folder of images (a phone's frames, an exported video, any camera's dump) with no
// dataset files around them:
//   FOLDER/*.png|jpg|...   the frames, in file-name order
// The camera comes from the command line: --intrinsics fx,fy,cx,cy[,k1,k2,p1,p2] (pixels of
// these images), --fov DEGREES (horizontal, when nothing better is known) or --calib
// camera.txt; a camera.txt inside the folder is used when none is given. Frame i is at
// i / fps (--fps; 30 Hz with a warning when not given). Ground truth only with
// --ground-truth (TUM or EuRoC file on the same clock, associated by nearest timestamp).

#include <filesystem>
#include <memory>

#include "mgso/io/dataset.h"
#include "mgso/io/dataset_options.h"

namespace mgso::io {

inline constexpr double kImageFolderDefaultFps = 30.0;

// True when `folder` directly holds at least one image file (for format detection, tried
// after every other folder layout).
bool LooksLikeImageFolder(const std::filesystem::path& folder);

// Throws InputError naming the folder when it holds no images or no calibration was given,
// and naming the file for an unreadable or differently sized image.
std::unique_ptr<Dataset> OpenImageFolderDataset(const std::filesystem::path& folder,
                                                const DatasetOptions& options);

}  // namespace mgso::io
