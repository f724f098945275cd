#pragma once
// The configuration options every dataset command takes: --format, --calib, --config and
// --set, and how they build the command's effective configuration.

#include <string>
#include <vector>

#include <CLI/App.hpp>

#include "mgso/io/config.h"
#include "mgso/io/dataset_options.h"
#include "mgso/util/options.h"

namespace mgso::app {

struct ConfigArgs {
  std::string format;
  std::string calibration;
  std::string config_file;
  std::vector<std::string> overrides;
};

inline void AddConfigOptions(CLI::App* sub, ConfigArgs* args) {
  sub->add_option("--format", args->format,
                  "force the dataset format (tum, euroc, replica, dso, video, camera)");
  sub->add_option("--calib", args->calibration, "DSO camera.txt overriding the dataset's");
  sub->add_option("--config", args->config_file, "YAML configuration file");
  sub->add_option("--set", args->overrides, "override one option, key=value (repeatable)")
      ->allow_extra_args(false);
}

// The YAML file, then the --set overrides, then --format and --calib (into `dataset`, the
// config's dataset options). Throws InputError naming a bad file or option.
template <class Config>
void LoadConfig(const ConfigArgs& args, Config& config, io::DatasetOptions& dataset) {
  if (!args.config_file.empty()) io::LoadOptionsYaml(args.config_file, config);
  ApplyOverrides(config, args.overrides);
  if (!args.format.empty()) dataset.format = args.format;
  if (!args.calibration.empty()) dataset.calibration = args.calibration;
}

}  // namespace mgso::app
