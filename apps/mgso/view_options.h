#pragma once
// The viewer's command-line options, shared by `mgso view` and `mgso run --view`.

#include <cstdio>
#include <string>

#include <CLI/App.hpp>

#include "mgso/viewer/viewer_server.h"

namespace mgso::app {

struct ViewerArgs {
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string assets;  // empty: beside the binary
};

inline void AddViewerOptions(CLI::App* sub, ViewerArgs* args) {
  sub->add_option("--port", args->port, "viewer port (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  sub->add_option("--host", args->host,
                  "address to serve on; 0.0.0.0 exposes the viewer to the network on purpose")
      ->capture_default_str();
  sub->add_option("--assets", args->assets,
                  "the built front end (default: viewer/ beside the binary, or MGSO_VIEWER_ASSETS)")
      ->check(CLI::ExistingDirectory);
}

inline viewer::ServerOptions ServerOptionsFrom(const ViewerArgs& args, bool live) {
  viewer::ServerOptions options;
  options.host = args.host;
  options.port = args.port;
  options.assets =
      args.assets.empty() ? viewer::DefaultAssetsFolder() : std::filesystem::path(args.assets);
  options.idle_priority = live;
  return options;
}

// Prints the page's address (on stdout, flushed: scripts and tests read it).
inline void AnnounceViewer(const viewer::ViewerServer& server) {
  if (!server.assets_built()) {
    std::fprintf(stderr,
                 "viewer: the front end is not built (run scripts/setup.sh, then rebuild); the "
                 "page will say so\n");
  }
  std::printf("viewer: %s\n", server.url().c_str());
  std::fflush(stdout);
}

}  // namespace mgso::app
