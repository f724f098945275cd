// mgso info DATASET [--format F] [--calib FILE | --intrinsics ... | --fov DEG] [--fps F]
// [--set key=value]: what MGSO reads from a
// dataset: its format, frames and timing, the input and undistorted cameras, the photometric
// calibration, exposures, ground-truth coverage and depth. Reads the listings and the first
// image, not every frame.

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "mgso/camera/undistorter.h"
#include "mgso/io/open_dataset.h"
#include "mgso/util/options.h"

#include "apps/mgso/commands.h"
#include "apps/mgso/config_args.h"

namespace mgso::app {
namespace {

// The options `--set` reaches, grouped as in a full configuration ("dataset.fps=20").
struct InfoOptions {
  io::DatasetOptions dataset;
  template <class V>
  void VisitFields(V&& v) {
    v("dataset", dataset);
  }
};

struct InfoArgs {
  std::string dataset;
  ConfigArgs input;  // the dataset options only (no --config, --set below)
  std::vector<std::string> assignments;
};

const char* ModeName(UndistortSpec::Mode mode) {
  switch (mode) {
    case UndistortSpec::Mode::kCrop:
      return "crop";
    case UndistortSpec::Mode::kNone:
      return "none";
    case UndistortSpec::Mode::kIntrinsics:
      return "given intrinsics";
  }
  return "?";
}

// Frame timing, exposure, ground-truth and depth counts from the metadata alone.
struct Coverage {
  int frames = 0;
  double first = 0.0;
  double last = 0.0;
  int with_pose = 0;
  int with_exposure = 0;
  int with_depth = 0;
};

std::optional<Coverage> MeasureCoverage(const io::Dataset& dataset) {
  const std::optional<int> size = dataset.size();
  if (!size || *size == 0 || !dataset.PeekFrame(0)) return std::nullopt;
  Coverage coverage;
  coverage.frames = *size;
  for (int i = 0; i < *size; ++i) {
    const io::FrameMetadata frame = *dataset.PeekFrame(i);
    if (i == 0) coverage.first = frame.timestamp;
    coverage.last = frame.timestamp;
    coverage.with_pose += frame.world_from_cam.has_value();
    coverage.with_exposure += frame.exposure_ms.has_value();
    coverage.with_depth += frame.has_depth;
  }
  return coverage;
}

void PrintTiming(const io::Dataset& dataset, const std::optional<Coverage>& coverage) {
  const io::SequenceInfo& info = dataset.info();
  if (coverage) {
    const double duration = coverage->last - coverage->first;
    std::printf("frames       %d\n", coverage->frames);
    std::printf("time         %.6f .. %.6f s (%.3f s)", coverage->first, coverage->last, duration);
    if (coverage->frames > 1 && duration > 0) {
      std::printf(", %.3f Hz measured", (coverage->frames - 1) / duration);
    }
    std::printf(", %.3g Hz nominal\n", info.fps);
    return;
  }
  const std::optional<int> size = dataset.size();
  if (size) {
    std::printf("frames       %d\n", *size);
    std::printf("time         %.3f s at %.3g Hz (timestamps come with the decoded frames)\n",
                *size / info.fps, info.fps);
  } else {
    std::printf("frames       live stream\n");
    std::printf("time         %.3g Hz nominal\n", info.fps);
  }
}

void PrintCameras(const io::SequenceInfo& info) {
  const Camera& input = info.calibration.input;
  std::printf("camera       %s %dx%d [%s]\n", ModelName(input).c_str(), input.width, input.height,
              JoinParams(Params(input)).c_str());
  std::printf("calibration  %s\n", info.calibration_source.c_str());
  const Undistorter undistorter(input, info.calibration.output, {}, info.calibration_source);
  const PinholeCamera& out = undistorter.output();
  std::printf("undistorted  Pinhole %dx%d [fx %.4f fy %.4f cx %.4f cy %.4f] (%s%s)\n", out.width,
              out.height, out.fx, out.fy, out.cx, out.cy, ModeName(info.calibration.output.mode),
              undistorter.is_identity() ? ", pass-through" : "");
}

void PrintGroundTruth(const io::Dataset& dataset, const std::optional<Coverage>& coverage) {
  const std::vector<io::TimedPose>& poses = dataset.ground_truth();
  if (poses.empty()) {
    std::printf("ground truth none\n");
    return;
  }
  const double first = poses.front().timestamp;
  const double last = poses.back().timestamp;
  std::printf("ground truth ");
  if (coverage) std::printf("%d/%d frames with a pose; ", coverage->with_pose, coverage->frames);
  std::printf("%zu poses over %.6f .. %.6f s (%.3f s) from %s\n", poses.size(), first, last,
              last - first, dataset.info().ground_truth_source.c_str());
}

int RunInfo(const InfoArgs& args) {
  InfoOptions options;
  ApplyOverrides(options, args.assignments);
  // Dedicated flags are the more specific request, so they win over --set.
  ApplyDatasetArgs(args.input, options.dataset);

  const std::unique_ptr<io::Dataset> dataset = io::OpenDataset(args.dataset, options.dataset);
  const io::SequenceInfo& info = dataset->info();
  const std::optional<Coverage> coverage = MeasureCoverage(*dataset);

  std::printf("dataset      %s\n", info.path.string().c_str());
  std::printf("format       %s\n", info.format.c_str());
  std::printf("name         %s\n", info.name.c_str());
  PrintTiming(*dataset, coverage);
  std::printf("images       %s\n", info.grayscale ? "grayscale (replicated to RGB)" : "colour");
  PrintCameras(info);
  std::printf("photometric  response %s, vignette %s\n",
              info.photometric.has_response() ? "yes" : "no",
              info.photometric.has_vignette() ? "yes" : "no");
  if (coverage && coverage->with_exposure > 0) {
    std::printf("exposure     %d/%d frames\n", coverage->with_exposure, coverage->frames);
  } else {
    std::printf("exposure     no\n");
  }
  PrintGroundTruth(*dataset, coverage);
  if (info.depth_scale && coverage) {
    std::printf("depth        %d/%d frames, %g per metre\n", coverage->with_depth, coverage->frames,
                *info.depth_scale);
  } else {
    std::printf("depth        no\n");
  }
  return kExitOk;
}

}  // namespace

Command RegisterInfoCommand(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* sub = app.add_subcommand(
      "info",
      "Describe a dataset: format, frames and timing, cameras, photometric calibration, "
      "ground truth and depth");
  sub->add_option("dataset", args->dataset,
                  "dataset folder (TUM RGB-D, EuRoC, Replica, DSO, KITTI, a folder of images), "
                  "video file, or camera")
      ->required();
  AddDatasetOptions(sub, &args->input);
  sub->add_option("--set", args->assignments,
                  "override an option, e.g. dataset.gt_tolerance_s=0.01 (repeatable)")
      ->allow_extra_args(false);
  return {sub, [args] { return RunInfo(*args); }};
}

}  // namespace mgso::app
