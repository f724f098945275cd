#pragma once
// The configuration options every dataset command takes: --format, --calib, --config and
// --set, and how they build the command's effective configuration.

#include <sstream>
#include <string>
#include <vector>

#include <CLI/App.hpp>
#include <CLI/Validators.hpp>

#include "mgso/io/config.h"
#include "mgso/io/dataset_options.h"
#include "mgso/util/options.h"

namespace mgso::app {

// Frame rates a command line may give (--fps): outside them a rate is a typo, and one near 0
// would make a real-time run wait for ever between frames.
inline constexpr double kMinRateHz = 0.01;
inline constexpr double kMaxRateHz = 10000.0;

// Option checks whose messages say what is wanted: "--fps: must be from 0.01 to 10000, got 0"
// (CLI11's own print every bound with six decimals, and DBL_MAX in full).
inline CLI::Validator InRange(double low, double high) {
  return CLI::Validator(
      [low, high](std::string& text) -> std::string {
        double value = 0.0;
        const bool ok = CLI::detail::lexical_cast(text, value) && value >= low && value <= high;
        if (ok) return {};
        std::ostringstream problem;
        problem << "must be from " << low << " to " << high << ", got " << text;
        return problem.str();
      },
      "");
}
inline CLI::Validator NonNegativeInteger() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        long long value = 0;
        if (CLI::detail::lexical_cast(text, value) && value >= 0) return {};
        return "must be a non-negative whole number, got " + text;
      },
      "");
}

struct ConfigArgs {
  std::string format;
  std::string calibration;
  std::vector<double> intrinsics;
  double fov_deg = 0.0;
  double fps = 0.0;
  std::string config_file;
  std::vector<std::string> overrides;
};

// The dataset options every dataset command takes. `with_fps`: also --fps (the input's
// frame rate; `mgso run` declares its own, which also paces the real-time stream).
inline void AddDatasetOptions(CLI::App* sub, ConfigArgs* args, bool with_fps = true) {
  sub->add_option("--format", args->format,
                  "force the dataset format (tum, euroc, replica, dso, kitti, images, video, "
                  "camera)");
  sub->add_option("--calib", args->calibration, "DSO camera.txt overriding the dataset's");
  sub->add_option("--intrinsics", args->intrinsics,
                  "camera of an image folder, video or camera: fx,fy,cx,cy[,k1,k2,p1,p2] in "
                  "pixels (radial-tangential distortion)")
      ->delimiter(',')
      ->allow_extra_args(false);
  sub->add_option("--fov", args->fov_deg,
                  "horizontal field of view in degrees of an image folder, video or camera "
                  "whose intrinsics are unknown (a centred pinhole)");
  if (with_fps) {
    sub->add_option("--fps", args->fps,
                    "frame rate of inputs without timestamps (image folders, DSO and KITTI "
                    "folders without times.txt); a video's rate instead of the container's")
        ->check(InRange(kMinRateHz, kMaxRateHz));
  }
}

inline void AddConfigOptions(CLI::App* sub, ConfigArgs* args, bool with_fps = true) {
  AddDatasetOptions(sub, args, with_fps);
  sub->add_option("--config", args->config_file, "YAML configuration file");
  sub->add_option("--set", args->overrides, "override one option, key=value (repeatable)")
      ->allow_extra_args(false);
}

// --format, --calib, --intrinsics, --fov and --fps into the dataset options (each only
// when given).
inline void ApplyDatasetArgs(const ConfigArgs& args, io::DatasetOptions& dataset) {
  if (!args.format.empty()) dataset.format = args.format;
  if (!args.calibration.empty()) dataset.calibration = args.calibration;
  if (!args.intrinsics.empty()) dataset.intrinsics = args.intrinsics;
  if (args.fov_deg != 0.0) dataset.fov_deg = args.fov_deg;
  if (args.fps != 0.0) dataset.fps = args.fps;
}

// The YAML file, then the --set overrides, then the dataset arguments (into `dataset`, the
// config's dataset options). Throws InputError naming a bad file or option.
template <class Config>
void LoadConfig(const ConfigArgs& args, Config& config, io::DatasetOptions& dataset) {
  if (!args.config_file.empty()) io::LoadOptionsYaml(args.config_file, config);
  ApplyOverrides(config, args.overrides);
  ApplyDatasetArgs(args, dataset);
}

}  // namespace mgso::app
