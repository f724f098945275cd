#include "mgso/system/output_folder.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "mgso/testing/temp_dir.h"
#include "mgso/util/atomic_file.h"
#include "mgso/util/error.h"

namespace mgso::system {
namespace {

namespace fs = std::filesystem;

std::string ErrorOf(const fs::path& path) {
  try {
    OutputFolder folder(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(OutputFolder, CreatesTheFolderAndRefusesASecondOwner) {
  testing::ScopedTempDir dir;
  const fs::path out = dir.path() / "a" / "b";
  {
    OutputFolder first(out);
    EXPECT_TRUE(fs::is_directory(out));
    // flock belongs to the open file: a second owner is refused even in this process.
    const std::string error = ErrorOf(out);
    EXPECT_NE(error.find("another running mgso (pid " + std::to_string(::getpid()) + ")"),
              std::string::npos)
        << error;
  }
  EXPECT_EQ(ErrorOf(out), "");  // released with its owner
}

TEST(OutputFolder, ALockOfAKilledOwnerDoesNotBlock) {
  testing::ScopedTempDir dir;
  const fs::path out = dir.path() / "run";
  // The child owns the folder and says so through a pipe (polling with ErrorOf from here
  // would take the lock itself and race the child for it).
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      OutputFolder owned(out);
      (void)!::write(ready[1], "1", 1);
      ::pause();
    } catch (...) {
    }
    ::_exit(1);
  }
  ::close(ready[1]);
  char owned = 0;
  ASSERT_EQ(::read(ready[0], &owned, 1), 1);
  ::close(ready[0]);
  EXPECT_NE(ErrorOf(out), "");
  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_EQ(ErrorOf(out), "");
}

TEST(OutputFolder, ClearsAnEarlierRunsOutputsAndNothingElse) {
  testing::ScopedTempDir dir;
  const fs::path out = dir.path() / "run";
  fs::create_directories(out / "renders");
  fs::create_directories(out / "report");
  for (const std::string_view name : RunOutputNames()) {
    if (name != "renders" && name != "report") std::ofstream(out / name) << "old";
  }
  std::ofstream(out / "renders" / "frame_000010.png") << "old";
  std::ofstream(out / "notes.txt") << "the user's";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  std::ofstream(TemporaryNameFor(out / "map.ply", child)) << "half a map";

  OutputFolder folder(out);
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(out)) left.push_back(e.path().filename());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{".mgso.lock", "notes.txt"}));
}

TEST(OutputFolder, AFileInTheWayIsAnErrorNamingIt) {
  testing::ScopedTempDir dir;
  std::ofstream(dir.path() / "file") << "x";
  const std::string error = ErrorOf(dir.path() / "file");
  EXPECT_NE(error.find((dir.path() / "file").string()), std::string::npos) << error;
  EXPECT_NE(error.find("not a folder"), std::string::npos) << error;
  const std::string below = ErrorOf(dir.path() / "file" / "sub");
  EXPECT_NE(below.find("cannot be created"), std::string::npos) << below;
  const std::string long_name = ErrorOf(dir.path() / std::string(300, 'n'));
  EXPECT_NE(long_name.find("cannot be created"), std::string::npos) << long_name;
}

}  // namespace
}  // namespace mgso::system
