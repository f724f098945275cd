#include "mgso/viewer/viewer_server.h"

#include <atomic>
#include <charconv>
#include <fstream>
#include <sstream>

#include <httplib.h>
#include <spdlog/spdlog.h>

#include "mgso/util/error.h"
#include "mgso/util/file_read.h"
#include "mgso/util/thread_priority.h"
#include "mgso/viewer/served_files.h"

namespace mgso::viewer {
namespace fs = std::filesystem;
using SteadyClock = std::chrono::steady_clock;
namespace {

// JSON without compression (see ContentTypeFor in served_files.cc).
constexpr const char* kJson = "application/json; charset=utf-8";

constexpr const char* kNotBuilt =
    "<!doctype html><title>MGSO viewer</title><body style='font-family:sans-serif'>"
    "<h1>The viewer's front end is not built</h1><p>Run <code>scripts/setup.sh</code> "
    "(it installs Node.js and the front end's packages) and rebuild "
    "(<code>scripts/build.sh</code>), or point <code>MGSO_VIEWER_ASSETS</code> at a built "
    "front end.</p></body>";

// Non-negative integer query parameter (0 when absent or malformed).
std::uint64_t QueryNumber(const httplib::Request& request, const char* name) {
  if (!request.has_param(name)) return 0;
  const std::string value = request.get_param_value(name);
  std::uint64_t number = 0;
  const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), number);
  return error == std::errc() && end == value.data() + value.size() ? number : 0;
}

void SendImage(httplib::Response& response, const std::optional<std::vector<std::uint8_t>>& image,
               const std::string& ext) {
  if (!image) {
    response.status = 404;
    response.set_content("no such image\n", "text/plain");
    return;
  }
  response.set_header("Cache-Control", "no-store");
  response.set_content(reinterpret_cast<const char*>(image->data()), image->size(),
                       ext == ".png" ? "image/png" : "image/jpeg");
}

void NotFound(httplib::Response& response) {
  response.status = 404;
  response.set_content("not found\n", "text/plain");
}

}  // namespace

fs::path DefaultAssetsFolder() {
  if (const char* env = std::getenv("MGSO_VIEWER_ASSETS"); env != nullptr && *env != '\0') {
    return env;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("viewer") : exe.parent_path() / "viewer";
}

struct ViewerServer::Impl {
  Impl(ViewerState& s, ServerOptions o) : state(s), options(std::move(o)) {}

  void SendFile(httplib::Response& response, const fs::path& root, const std::string& name) {
    const std::optional<fs::path> file = ResolveServedFile(root, name);
    if (!file) return NotFound(response);
    try {
      const std::string body = ReadFileChecked(*file, MaxInMemoryFileBytes());
      response.set_content(body, ContentTypeFor(name).c_str());
    } catch (const InputError&) {
      NotFound(response);
    }
  }

  void Routes();

  ViewerState& state;
  ServerOptions options;
  httplib::Server server;
  std::thread thread;
  std::atomic<bool> stopping{false};
  std::atomic<int> event_clients{0};
  std::atomic<SteadyClock::rep> last_request{0};
  int port = 0;
};

void ViewerServer::Impl::Routes() {
  const bool idle = options.idle_priority;
  server.set_pre_routing_handler([this, idle](const httplib::Request&, httplib::Response&) {
    thread_local bool lowered = false;  // once per pool thread (best effort: logged if not)
    if (idle && !lowered) {
      SetThisThreadsPriority("idle");
      lowered = true;
    }
    last_request.store(SteadyClock::now().time_since_epoch().count());
    return httplib::Server::HandlerResponse::Unhandled;
  });
  server.Get("/", [this](const httplib::Request&, httplib::Response& response) {
    if (!fs::exists(options.assets / "index.html")) {
      response.status = 503;
      response.set_content(kNotBuilt, "text/html; charset=utf-8");
      return;
    }
    SendFile(response, options.assets, "index.html");
  });
  server.Get(R"(/assets/(.+))",
             [this](const httplib::Request& request, httplib::Response& response) {
               SendFile(response, options.assets, request.matches[1]);
             });
  server.Get(R"(/run/(.+))", [this](const httplib::Request& request, httplib::Response& response) {
    if (state.run_dir().empty()) return NotFound(response);
    SendFile(response, state.run_dir(), request.matches[1]);
  });
  server.Get("/api/info", [this](const httplib::Request&, httplib::Response& response) {
    response.set_content(state.Info().dump(), kJson);
  });
  server.Get("/api/trajectory",
             [this](const httplib::Request& request, httplib::Response& response) {
               response.set_content(state.Trajectory(QueryNumber(request, "since")).dump(), kJson);
             });
  server.Get("/api/points", [this](const httplib::Request&, httplib::Response& response) {
    const std::optional<std::string> points = state.Points();
    if (!points) return NotFound(response);
    response.set_content(*points, "application/octet-stream");
  });
  server.Get("/api/map", [this](const httplib::Request& request, httplib::Response& response) {
    const auto since = static_cast<std::uint32_t>(
        std::min<std::uint64_t>(QueryNumber(request, "since"), UINT32_MAX));
    response.set_header("Cache-Control", "no-store");
    response.set_content(state.MapDelta(since), "application/octet-stream");
  });
  server.Get("/api/metrics", [this](const httplib::Request&, httplib::Response& response) {
    response.set_content(state.Metrics(), kJson);
  });
  server.Get("/api/files", [this](const httplib::Request&, httplib::Response& response) {
    nlohmann::json files = nlohmann::json::array();
    if (!state.run_dir().empty()) {
      for (const std::string& name : ListServedFiles(state.run_dir())) files.push_back(name);
    }
    response.set_content(nlohmann::json{{"files", files}}.dump(), kJson);
  });
  server.Get(R"(/api/frames/(\d{1,9})/(render|input)(\.png|\.jpg))",
             [this](const httplib::Request& request, httplib::Response& response) {
               const std::size_t k = std::stoul(request.matches[1]);
               const std::string ext = request.matches[3];
               SendImage(response,
                         request.matches[2] == "render" ? state.FrameRender(k, ext)
                                                        : state.FrameInput(k, ext),
                         ext);
             });
  server.Get(R"(/api/live/(frame|render)(\.png|\.jpg))", [this](const httplib::Request& request,
                                                                httplib::Response& response) {
    const std::string ext = request.matches[2];
    SendImage(response,
              request.matches[1] == "frame" ? state.LiveFrameImage(ext) : state.LiveRender(ext),
              ext);
  });
  server.Get("/api/events", [this](const httplib::Request&, httplib::Response& response) {
    response.set_header("Cache-Control", "no-store");
    auto seen = std::make_shared<std::uint64_t>(0);
    event_clients.fetch_add(1);
    response.set_chunked_content_provider(
        "text/event-stream",
        [this, seen](std::size_t, httplib::DataSink& sink) {
          if (stopping.load()) {
            sink.done();
            return true;
          }
          std::uint64_t sequence = 0;
          const nlohmann::json stats =
              state.WaitForStats(*seen, std::chrono::milliseconds(500), &sequence);
          if (sequence == *seen && !stats.value("done", false)) {
            // Nothing new: a comment line keeps the connection (and notices a gone client).
            static constexpr char kKeepAlive[] = ": keep-alive\n\n";
            return sink.write(kKeepAlive, sizeof(kKeepAlive) - 1);
          }
          *seen = sequence;
          const std::string message = "event: stats\ndata: " + stats.dump() + "\n\n";
          if (!sink.write(message.data(), message.size())) return false;
          if (stats.value("done", false)) sink.done();
          return true;
        },
        [this](bool) { event_clients.fetch_sub(1); });
  });
  server.set_exception_handler(
      [](const httplib::Request& request, httplib::Response& response, std::exception_ptr error) {
        std::string what = "unknown error";
        try {
          std::rethrow_exception(error);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        spdlog::warn("viewer: {} {}: {}", request.method, request.path, what);
        response.status = 500;
        response.set_content("internal error\n", "text/plain");
      });
}

ViewerServer::ViewerServer(ViewerState& state, ServerOptions options)
    : impl_(std::make_unique<Impl>(state, std::move(options))) {
  impl_->Routes();
  // SO_REUSEADDR only: cpp-httplib's default also sets SO_REUSEPORT, with which a second
  // viewer on a port in use would silently share it instead of failing.
  impl_->server.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<void*>(&yes), sizeof(yes));
  });
  impl_->server.set_keep_alive_timeout(1);
  impl_->server.set_read_timeout(1, 0);
}

ViewerServer::~ViewerServer() { Stop(); }

int ViewerServer::Start() {
  Impl& impl = *impl_;
  const std::string where = impl.options.host + ":" + std::to_string(impl.options.port);
  if (impl.options.port == 0) {
    impl.port = impl.server.bind_to_any_port(impl.options.host);
    if (impl.port <= 0) throw InputError("viewer address " + where, "cannot be bound");
  } else {
    if (!impl.server.bind_to_port(impl.options.host, impl.options.port)) {
      throw InputError("viewer address " + where,
                       "cannot be bound (in use, or not an address here)");
    }
    impl.port = impl.options.port;
  }
  impl.thread = std::thread([&impl] { impl.server.listen_after_bind(); });
  return impl.port;
}

void ViewerServer::Linger(std::chrono::milliseconds quiet, std::chrono::milliseconds at_most) {
  const SteadyClock::time_point end = SteadyClock::now() + at_most;
  while (SteadyClock::now() < end) {
    const SteadyClock::time_point last{SteadyClock::duration(impl_->last_request.load())};
    if (impl_->event_clients.load() == 0 && SteadyClock::now() - last >= quiet) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void ViewerServer::Stop() {
  Impl& impl = *impl_;
  if (!impl.thread.joinable()) return;
  impl.stopping.store(true);
  impl.state.WakeAll();
  impl.server.stop();
  impl.thread.join();
}

std::string ViewerServer::url() const {
  const std::string& host = impl_->options.host;
  const std::string shown = host == "0.0.0.0" || host.empty() ? "127.0.0.1" : host;
  return "http://" + shown + ":" + std::to_string(impl_->port) + "/";
}

bool ViewerServer::assets_built() const { return fs::exists(impl_->options.assets / "index.html"); }

}  // namespace mgso::viewer
