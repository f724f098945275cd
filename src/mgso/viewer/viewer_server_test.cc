// The viewer's server over real sockets: its API answers what docs/viewer_api.md says, and
// no request leaves the folders it serves.

#include "mgso/viewer/viewer_server.h"

#include <fstream>

#include <gtest/gtest.h>
#include <httplib.h>

#include "mgso/image/image_io.h"
#include "mgso/testing/temp_dir.h"

namespace mgso::viewer {
namespace {
namespace fs = std::filesystem;

PinholeCamera Camera() { return {64, 48, 60.0, 60.0, 31.5, 23.5}; }

// A small map in front of the camera at the origin (z forward).
splat::Gaussians SmallMap() {
  splat::Gaussians g = splat::Gaussians::Zeros(30, 0);
  for (int i = 0; i < 30; ++i) {
    g.position[3 * i] = 0.1f * static_cast<float>(i % 6) - 0.25f;
    g.position[3 * i + 1] = 0.1f * static_cast<float>(i / 6) - 0.2f;
    g.position[3 * i + 2] = 2.0f;
    for (int k = 0; k < 3; ++k) g.log_scale[3 * i + k] = std::log(0.05f);
    g.rotation[4 * i] = 1.0f;
    g.opacity_logit[i] = 3.0f;
    g.color[3 * i] = 1.0f;
  }
  return g;
}

class ViewerServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    run_ = dir_.path() / "run";
    assets_ = dir_.path() / "assets";
    fs::create_directories(run_);
    fs::create_directories(assets_);
    std::ofstream(run_ / "metrics.json") << R"({"frames": 3})";
    std::ofstream(run_ / ".mgso.lock") << "1";
    std::ofstream(dir_.path() / "secret.txt") << "root:x:0:0";
    fs::create_symlink(dir_.path() / "secret.txt", run_ / "link.txt");
    std::ofstream(assets_ / "index.html") << "<!doctype html><title>page</title>";
    std::ofstream(assets_ / "viewer.js") << "console.log(1)";
    RunData data;
    data.dir = run_;
    data.title = "run";
    data.camera = Camera();
    for (int i = 0; i < 3; ++i) {
      data.estimate.push_back({1.0 + i, 0, SE3d(SO3d(), Vec3d(0.01 * i, 0, 0))});
    }
    data.keyframes = {data.estimate.front()};
    data.map = std::make_shared<const splat::Gaussians>(SmallMap());
    data.metrics_json = R"({"frames": 3})";
    state_ = std::make_unique<ViewerState>(std::move(data), nullptr);
    ServerOptions options;
    options.port = 0;
    options.assets = assets_;
    server_ = std::make_unique<ViewerServer>(*state_, options);
    port_ = server_->Start();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_url_encode(false);  // requests exactly as written
  }
  void TearDown() override { server_->Stop(); }

  testing::ScopedTempDir dir_;
  fs::path run_, assets_;
  std::unique_ptr<ViewerState> state_;
  std::unique_ptr<ViewerServer> server_;
  std::unique_ptr<httplib::Client> client_;
  int port_ = 0;
};

TEST_F(ViewerServerTest, ServesThePageTheApiAndTheRunFolder) {
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(port_) + "/");
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("page"), std::string::npos);
  auto script = client_->Get("/assets/viewer.js");
  ASSERT_TRUE(script);
  EXPECT_EQ(script->get_header_value("Content-Type"), "application/javascript; charset=utf-8");
  // Sent as it is even to a browser that accepts compression (see ContentTypeFor).
  auto compressible = client_->Get("/assets/viewer.js", {{"Accept-Encoding", "gzip, deflate, br"}});
  ASSERT_TRUE(compressible);
  EXPECT_FALSE(compressible->has_header("Content-Encoding"));
  auto api = client_->Get("/api/info", {{"Accept-Encoding", "gzip, deflate, br"}});
  ASSERT_TRUE(api);
  EXPECT_FALSE(api->has_header("Content-Encoding"));

  auto info = client_->Get("/api/info");
  ASSERT_TRUE(info);
  const nlohmann::json i = nlohmann::json::parse(info->body);
  EXPECT_EQ(i["mode"], "run");
  EXPECT_EQ(i["camera"]["width"], 64);
  EXPECT_EQ(i["poses"], 3);
  EXPECT_TRUE(i["has_map"]);
  EXPECT_FALSE(i["has_points"]);
  EXPECT_EQ(client_->Get("/api/points")->status, 404);

  const nlohmann::json t = nlohmann::json::parse(client_->Get("/api/trajectory?since=1")->body);
  EXPECT_EQ(t["total"], 3);
  ASSERT_EQ(t["estimate"].size(), 2u);
  EXPECT_DOUBLE_EQ(t["estimate"][1]["p"][0].get<double>(), 0.02);
  EXPECT_EQ(t["estimate"][0]["q"][0], 1.0);  // w first

  const MapDelta delta = ParseMapDelta(client_->Get("/api/map?since=0")->body);
  EXPECT_EQ(delta.changed.size(), 30u);
  const MapDelta none =
      ParseMapDelta(client_->Get("/api/map?since=" + std::to_string(delta.version))->body);
  EXPECT_TRUE(none.changed.empty());

  EXPECT_EQ(client_->Get("/api/metrics")->body, R"({"frames": 3})");
  const nlohmann::json files = nlohmann::json::parse(client_->Get("/api/files")->body);
  EXPECT_EQ(files["files"], nlohmann::json::array({"metrics.json"}));
  EXPECT_EQ(client_->Get("/run/metrics.json")->status, 200);

  // The render at pose 0 shows the map; out-of-range poses and missing inputs are 404.
  auto render = client_->Get("/api/frames/0/render.png");
  ASSERT_TRUE(render);
  ASSERT_EQ(render->status, 200);
  const ImageRgb8 image =
      DecodeImageRgb(std::vector<std::uint8_t>(render->body.begin(), render->body.end()), "render");
  EXPECT_EQ(image.width(), 64);
  EXPECT_GT(image(32, 24, 0), 150);                    // red in the middle
  EXPECT_GT(image(32, 24, 0), image(32, 24, 1) + 40);  // f_dc = (1, 0, 0)
  EXPECT_EQ(image(0, 0, 0), 0);                        // black background in the corner
  EXPECT_EQ(client_->Get("/api/frames/3/render.png")->status, 404);
  EXPECT_EQ(client_->Get("/api/frames/0/input.jpg")->status, 404);
  EXPECT_EQ(client_->Get("/api/live/frame.jpg")->status, 404);

  // A finished run's event stream sends its stats once, done.
  auto events = client_->Get("/api/events");
  ASSERT_TRUE(events);
  EXPECT_NE(events->body.find("event: stats"), std::string::npos);
  EXPECT_NE(events->body.find("\"done\":true"), std::string::npos);
}

TEST_F(ViewerServerTest, RefusesPathsOutOfItsFolders) {
  // Raw request lines: the client must not normalize them.
  for (const char* path :
       {"/run/../secret.txt", "/run/..%2fsecret.txt", "/run/%2e%2e/secret.txt",
        "/run/%2E%2E%2Fsecret.txt", "/assets/../run/metrics.json", "/assets/../../secret.txt",
        "/run//etc/passwd", "/run/.mgso.lock", "/run/link.txt", "/run/%00metrics.json", "/run/",
        "/assets/", "/../secret.txt"}) {
    httplib::Request request;
    request.method = "GET";
    request.path = path;
    httplib::Response response;
    httplib::Error error = httplib::Error::Success;
    ASSERT_TRUE(client_->send(request, response, error)) << path;
    EXPECT_TRUE(response.status == 404 || response.status == 403 || response.status == 400)
        << path << ": " << response.status;
    EXPECT_EQ(response.body.find("root:"), std::string::npos) << path;
  }
  // A port already in use is an error naming the address.
  ServerOptions taken;
  taken.port = port_;
  ViewerServer second(*state_, taken);
  EXPECT_THROW(second.Start(), InputError);
}

// Without a built front end the page says how to build it (and the API still works).
TEST_F(ViewerServerTest, SaysHowToBuildAMissingFrontEnd) {
  ServerOptions options;
  options.port = 0;
  options.assets = dir_.path() / "no-assets";
  ViewerServer bare(*state_, options);
  EXPECT_FALSE(bare.assets_built());
  httplib::Client client("127.0.0.1", bare.Start());
  auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 503);
  EXPECT_NE(page->body.find("scripts/setup.sh"), std::string::npos);
  EXPECT_EQ(client.Get("/api/info")->status, 200);
}

}  // namespace
}  // namespace mgso::viewer
