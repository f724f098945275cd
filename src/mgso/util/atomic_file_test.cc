#include "mgso/util/atomic_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "mgso/util/error.h"

namespace mgso {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mgso_atomic_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string Read(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // Every name in the folder.
  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path dir_;
};

TEST_F(AtomicFileTest, WritesAndReplacesWholeFilesAndLeavesNoTemporary) {
  const fs::path path = dir_ / "map.ply";
  WriteFileAtomic(path, "first");
  EXPECT_EQ(Read(path), "first");
  const std::string big(3 << 20, 'x');
  WriteFileAtomic(path, big);
  EXPECT_EQ(Read(path), big);
  WriteFileAtomic(path, "");
  EXPECT_EQ(Read(path), "");
  EXPECT_EQ(Names(), std::vector<std::string>{"map.ply"});
}

TEST_F(AtomicFileTest, FailureNamesThePathAndKeepsTheOldFile) {
  const fs::path missing = dir_ / "no_such_folder" / "trajectory.txt";
  try {
    WriteFileAtomic(missing, "x");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  // A folder in the way of the file: the rename fails, the folder and the folder's
  // neighbours stay as they were, no temporary is left.
  fs::create_directories(dir_ / "metrics.json");
  WriteFileAtomic(dir_ / "kept.txt", "old");
  EXPECT_THROW(WriteFileAtomic(dir_ / "metrics.json", "{}"), InputError);
  EXPECT_TRUE(fs::is_directory(dir_ / "metrics.json"));
  EXPECT_EQ(Read(dir_ / "kept.txt"), "old");
  EXPECT_EQ(Names(), (std::vector<std::string>{"kept.txt", "metrics.json"}));
}

TEST_F(AtomicFileTest, StaleTemporariesOfDeadWritersAreRemoved) {
  // A writer that died (a child that has exited and been reaped) and one that runs (us).
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const fs::path dead = TemporaryNameFor(dir_ / "map.ply", child);
  const fs::path alive = TemporaryNameFor(dir_ / "points.ply", ::getpid());
  std::ofstream(dead) << "half a map";
  std::ofstream(alive) << "being written";
  std::ofstream(dir_ / ".notes.tmp-abc") << "not ours";
  std::ofstream(dir_ / "map.ply.tmp-1") << "not hidden: not ours";
  EXPECT_EQ(dead.filename().string(), ".map.ply.tmp-" + std::to_string(child));
  EXPECT_EQ(RemoveStaleTemporaries(dir_), 1);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(alive));
  EXPECT_TRUE(fs::exists(dir_ / ".notes.tmp-abc"));
  EXPECT_TRUE(fs::exists(dir_ / "map.ply.tmp-1"));
  EXPECT_EQ(RemoveStaleTemporaries(dir_ / "missing"), 0);
}

// A writer killed in the middle of writing leaves the old file whole.
TEST_F(AtomicFileTest, KilledWriterLeavesTheOldFile) {
  const fs::path path = dir_ / "metrics.json";
  WriteFileAtomic(path, "old");
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_fds[0]);
    const std::string big(64 << 20, 'n');
    (void)!::write(pipe_fds[1], "s", 1);  // started
    for (;;) WriteFileAtomic(path, big);
  }
  ::close(pipe_fds[1]);
  char started = 0;
  ASSERT_EQ(::read(pipe_fds[0], &started, 1), 1);
  ::close(pipe_fds[0]);
  ::usleep(30000);
  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const std::string content = Read(path);
  EXPECT_TRUE(content == "old" || content.size() == (64u << 20)) << content.size();
  RemoveStaleTemporaries(dir_);
  EXPECT_EQ(Names(), std::vector<std::string>{"metrics.json"});
}

}  // namespace
}  // namespace mgso
