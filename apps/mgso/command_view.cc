// `mgso view RUN_DIR`: serves the browser viewer for a finished run (docs/viewer.md) until
// Ctrl-C (or SIGTERM/SIGHUP); exit 0 on such a stop.

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include <spdlog/spdlog.h>

#include "mgso/viewer/viewer_server.h"

#include "apps/mgso/commands.h"
#include "apps/mgso/config_args.h"
#include "apps/mgso/interrupt.h"
#include "apps/mgso/view_options.h"

namespace mgso::app {
namespace {

struct ViewArgs {
  std::string run_dir;
  ViewerArgs viewer;
};

int RunViewCommand(const ViewArgs& args) {
  InterruptScope interrupt;
  viewer::RunData run = viewer::LoadRunFolder(args.run_dir);
  std::string why_not;
  std::unique_ptr<viewer::InputFrames> frames = viewer::OpenRunDataset(run, &why_not);
  if (frames != nullptr) {
    viewer::AddInputFrames(*frames, &run);
  } else {
    spdlog::warn("{}: input frames and ground truth not shown: {}", args.run_dir, why_not);
  }
  viewer::ViewerState state(std::move(run), std::move(frames));
  viewer::ViewerServer server(state, ServerOptionsFrom(args.viewer, /*live=*/false));
  server.Start();
  AnnounceViewer(server);
  while (interrupt.signal() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  server.Stop();
  return kExitOk;  // stopping is how this command ends
}

}  // namespace

Command RegisterViewCommand(CLI::App& app) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* sub = app.add_subcommand(
      "view", "Serves a web page showing a run: its map, trajectory, points, frames and metrics");
  sub->add_option("run", args->run_dir, "run folder (what mgso run wrote)")->required();
  AddViewerOptions(sub, &args->viewer);
  return {sub, [args] { return RunViewCommand(*args); }};
}

}  // namespace mgso::app
