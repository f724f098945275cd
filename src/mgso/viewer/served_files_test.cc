#include "mgso/viewer/served_files.h"

#include <fstream>

#include <gtest/gtest.h>

#include "mgso/testing/temp_dir.h"

namespace mgso::viewer {
namespace {
namespace fs = std::filesystem;

class ServedFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_.path() / "run";
    fs::create_directories(root_ / "report");
    Write(root_ / "metrics.json");
    Write(root_ / "report" / "plot.png");
    Write(root_ / ".mgso.lock");
    Write(dir_.path() / "secret.txt");
    fs::create_symlink(dir_.path() / "secret.txt", root_ / "outside.txt");
    fs::create_symlink(root_ / "metrics.json", root_ / "inside.json");
    fs::create_symlink("/etc", root_ / "etc");
  }
  static void Write(const fs::path& path) { std::ofstream(path) << "x"; }
  testing::ScopedTempDir dir_;
  fs::path root_;
};

TEST_F(ServedFilesTest, ServesRegularFilesInsideTheRoot) {
  EXPECT_EQ(ResolveServedFile(root_, "metrics.json"), fs::canonical(root_ / "metrics.json"));
  EXPECT_TRUE(ResolveServedFile(root_, "report/plot.png"));
  EXPECT_TRUE(ResolveServedFile(root_, "inside.json"));  // a link that stays inside
}

TEST_F(ServedFilesTest, RefusesEveryWayOut) {
  for (const char* name :
       {"", "/etc/passwd", "../secret.txt", "report/../../secret.txt", "./metrics.json",
        "report//plot.png", "report/", ".mgso.lock", "outside.txt", "etc/passwd", "report",
        "..\\secret.txt", "missing.json", "report/./plot.png"}) {
    EXPECT_FALSE(ResolveServedFile(root_, name)) << name;
  }
  EXPECT_FALSE(ResolveServedFile(root_, std::string("metrics.json\0x", 14)));
}

TEST_F(ServedFilesTest, ListsWhatItServes) {
  const std::vector<std::string> files = ListServedFiles(root_);
  EXPECT_EQ(files, (std::vector<std::string>{"inside.json", "metrics.json", "report/plot.png"}));
  EXPECT_EQ(ContentTypeFor("a/b.png"), "image/png");
  EXPECT_EQ(ContentTypeFor("viewer.js"), "application/javascript; charset=utf-8");
  EXPECT_EQ(ContentTypeFor("map.ply"), "application/octet-stream");
}

}  // namespace
}  // namespace mgso::viewer
