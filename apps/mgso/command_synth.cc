// mgso synth OUT [options]: renders a synthetic sequence (textured ray-traced scene, looping
// hand-held trajectory, exact intrinsics, ground-truth poses and depth) into OUT in the TUM,
// DSO or Replica layout. With nothing but OUT it writes the built-in default: the "room"
// scene, 300 frames at 640×480 and 30 fps, seed 0, TUM layout.

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "mgso/io/config.h"
#include "mgso/synth/scene_library.h"
#include "mgso/synth/sequence_writer.h"
#include "mgso/synth/synth_options.h"
#include "mgso/util/options.h"
#include "mgso/util/progress.h"
#include "mgso/util/thread_pool.h"
#include "mgso/util/timer.h"

#include "apps/mgso/commands.h"
#include "apps/mgso/config_args.h"

namespace mgso::app {
namespace {

struct SynthArgs {
  std::string output;
  std::string config;
  synth::SynthOptions cli;  // values of the command-line options (applied when given)
  std::vector<std::string> overrides;
};

// Defaults, then the config file, then the options given on the command line, then --set.
synth::SynthOptions EffectiveOptions(const SynthArgs& args, const CLI::App& sub) {
  synth::SynthOptions options;
  if (!args.config.empty()) io::LoadOptionsYaml(args.config, options);
  auto given = [&](const char* name) { return sub.count(name) > 0; };
  const synth::SynthOptions& cli = args.cli;
  if (given("--scene")) options.scene = cli.scene;
  if (given("--format")) options.format = cli.format;
  if (given("--frames")) options.frames = cli.frames;
  if (given("--width")) options.width = cli.width;
  if (given("--height")) options.height = cli.height;
  if (given("--fps")) options.fps = cli.fps;
  if (given("--seed")) options.seed = cli.seed;
  if (given("--threads")) options.threads = cli.threads;
  if (given("--exposure-changes")) options.photometric.exposure_changes = true;
  if (given("--vignette")) options.photometric.vignette = true;
  if (given("--response")) options.photometric.response = true;
  if (given("--motion-blur")) options.photometric.motion_blur = true;
  if (given("--noise")) options.photometric.noise_sigma = cli.photometric.noise_sigma;
  ApplyOverrides(options, args.overrides);
  options.Validate();
  return options;
}

int RunSynth(const SynthArgs& args, const CLI::App& sub) {
  const synth::SynthOptions options = EffectiveOptions(args, sub);
  spdlog::info("synth: scene '{}', {} frames {}x{} at {} fps, seed {}, {} layout", options.scene,
               options.frames, options.width, options.height, options.fps, options.seed,
               options.format);
  Stopwatch watch;
  std::unique_ptr<ProgressReporter> progress;
  // MGSO_RENDER_CACHE (a folder) keeps scene bakes and frames between runs (the test suite).
  synth::WriteSequence(
      args.output, options,
      [&](int done, int total) {
        // Created on the first frame, so that scene building does not count in its rate.
        if (!progress) progress = std::make_unique<ProgressReporter>("synth", total);
        progress->Update(done);
      },
      synth::RenderCacheFromEnvironment());
  if (progress) progress->Finish();
  std::printf("wrote %d frames of '%s' (%dx%d, %s) to %s in %.1f s\n", options.frames,
              options.scene.c_str(), options.width, options.height, options.format.c_str(),
              args.output.c_str(), watch.ElapsedSeconds());
  return kExitOk;
}

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

Command RegisterSynthCommand(CLI::App& app) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* sub = app.add_subcommand(
      "synth",
      "Render a synthetic sequence with exact ground truth (poses, depth, intrinsics) into a "
      "TUM, DSO or Replica dataset folder");
  synth::SynthOptions& cli = args->cli;
  sub->add_option("output", args->output, "output folder (new, empty, or a previous synth output)")
      ->required();
  sub->add_option("--scene", cli.scene, "scene: " + Join(synth::SceneNames()))
      ->capture_default_str();
  sub->add_option("--format", cli.format, "layout: " + Join(synth::SequenceFormats()))
      ->capture_default_str();
  sub->add_option("--frames", cli.frames, "number of frames (the trajectory loops over them)")
      ->capture_default_str();
  sub->add_option("--width", cli.width, "image width")->capture_default_str();
  sub->add_option("--height", cli.height, "image height")->capture_default_str();
  sub->add_option("--fps", cli.fps, "frame rate")
      ->capture_default_str()
      ->check(InRange(0.01, 1000.0));
  sub->add_option("--seed", cli.seed, "seed of textures, layout details, trajectory and noise")
      ->capture_default_str();
  sub->add_option("--threads", cli.threads, "worker threads (0: one per core)")
      ->capture_default_str()
      ->check(InRange(0, kMaxThreads));
  sub->add_flag("--exposure-changes", cli.photometric.exposure_changes,
                "vary the exposure time smoothly (recorded in times.txt)");
  sub->add_flag("--vignette", cli.photometric.vignette, "radial vignetting (writes vignette.png)");
  sub->add_flag("--response", cli.photometric.response,
                "nonlinear camera response (writes its inverse as pcalib.txt)");
  sub->add_option("--noise", cli.photometric.noise_sigma,
                  "Gaussian sensor noise, standard deviation in 8-bit levels")
      ->capture_default_str();
  sub->add_flag("--motion-blur", cli.photometric.motion_blur,
                "average sub-frames over the exposure time");
  sub->add_option("--config", args->config,
                  "YAML file of options (e.g. a previous synth_config.yaml), applied before the "
                  "other options");
  sub->add_option("--set", args->overrides,
                  "override any option, key=value (e.g. --set trajectory.max_speed_m_s=0.3)")
      ->allow_extra_args(false);  // one key=value per --set, so OUT can follow it
  return {sub, [args, sub] { return RunSynth(*args, *sub); }};
}

}  // namespace mgso::app
