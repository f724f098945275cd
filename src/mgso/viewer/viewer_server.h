#pragma once
// The viewer's HTTP server (cpp-httplib): the built front end, the run folder's files
// (read-only, served_files.h) and the API of docs/viewer_api.md over a ViewerState.
//
// Threads: cpp-httplib's pool answers requests; Start() runs the accept loop in a thread of
// its own. In live mode every handler thread drops to the idle scheduling class before its
// first response, so that what the viewer renders and encodes only takes CPU time the run
// leaves.

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "mgso/viewer/viewer_state.h"

namespace mgso::viewer {

struct ServerOptions {
  std::string host = "127.0.0.1";  // loopback unless exposed on purpose (--host)
  int port = 8080;                 // 0: any free port
  std::filesystem::path assets;    // the built front end (index.html, viewer.js, ...)
  bool idle_priority = false;      // handler threads at the idle class (live runs)
};

// The built front end beside the binary (<dir of the executable>/viewer), unless
// MGSO_VIEWER_ASSETS names another folder.
std::filesystem::path DefaultAssetsFolder();

class ViewerServer {
 public:
  ViewerServer(ViewerState& state, ServerOptions options);
  ~ViewerServer();  // Stop()
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;

  // Binds and starts serving; returns the port. InputError when the address cannot be bound.
  int Start();
  // Keeps serving until no page holds an event stream and no request came for `quiet`, or
  // for `at_most`: a live run's pages fetch the final map after "done" before the process
  // ends.
  void Linger(std::chrono::milliseconds quiet, std::chrono::milliseconds at_most);
  // Stops accepting, ends the event streams, joins.
  void Stop();
  std::string url() const;
  // False when the assets folder has no index.html (the page then says how to build it).
  bool assets_built() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mgso::viewer
