#include "mgso/io/image_folder_dataset.h"

#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "mgso/image/image_io.h"
#include "mgso/io/dataset_files.h"
#include "mgso/io/image_sequence_dataset.h"
#include "mgso/io/pose_association.h"
#include "mgso/util/error.h"

namespace mgso::io {

bool LooksLikeImageFolder(const std::filesystem::path& folder) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    if (entry.is_regular_file(ec) && IsImageFileName(entry.path())) return true;
  }
  return false;
}

std::unique_ptr<Dataset> OpenImageFolderDataset(const std::filesystem::path& folder,
                                                const DatasetOptions& options) {
  const std::vector<std::filesystem::path> images = ListImageFiles(folder);
  if (images.empty()) throw InputError(folder.string(), "holds no image files");

  SequenceInfo info;
  info.format = "images";
  info.name = SequenceName(folder);
  info.path = folder;
  // The intrinsics given on the command line are in pixels of these images: their size
  // comes from the first one.
  ReadImageInfo first;
  const ImageRgb8 first_image = ReadImageRgb(images.front().string(), &first);
  std::optional<CalibrationFile> calibration =
      CalibrationFromOptions(options, first_image.width(), first_image.height());
  if (!calibration) calibration = FindCalibrationFile(folder, options);
  if (!calibration) {
    throw InputError(folder.string(),
                     "is a folder of images without a calibration; give the camera with "
                     "--intrinsics fx,fy,cx,cy[,k1,k2,p1,p2] (pixels), --fov DEGREES "
                     "(horizontal field of view, when unknown) or --calib camera.txt");
  }
  info.calibration = calibration->calibration;
  info.calibration_source = calibration->source;

  info.fps = options.fps > 0 ? options.fps : kImageFolderDefaultFps;
  if (options.fps <= 0) {
    spdlog::warn("{}: a folder of images has no timestamps; playing it at {} Hz (set --fps)",
                 folder.string(), info.fps);
  }
  std::vector<double> timestamps;
  timestamps.reserve(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    timestamps.push_back(static_cast<double>(i) / info.fps);
  }

  std::vector<TimedPose> ground_truth;
  if (!options.ground_truth.empty()) {
    ground_truth = ReadGroundTruthFile(options.ground_truth);
    info.ground_truth_source = options.ground_truth;
  }
  const std::vector<std::optional<SE3d>> poses =
      AssociatePoses(ground_truth, timestamps, options.gt_tolerance_s, PoseAssociation::kNearest);

  return std::make_unique<ImageSequenceDataset>(
      std::move(info), ImageEntries(images, timestamps, poses), std::move(ground_truth));
}

}  // namespace mgso::io
