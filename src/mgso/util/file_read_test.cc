#include "mgso/util/file_read.h"

#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "mgso/testing/expect_error.h"
#include "mgso/testing/temp_dir.h"
#include "mgso/util/error.h"

namespace mgso {
namespace {

using testing::ExpectInputError;

TEST(ReadFileChecked, ReadsARegularFile) {
  testing::ScopedTempDir dir;
  const auto path = dir.WriteFile("a.txt", "one\ntwo\n");
  EXPECT_EQ(ReadFileChecked(path, 100), "one\ntwo\n");
  EXPECT_EQ(ReadFileChecked(dir.WriteFile("empty.txt", ""), 100), "");
}

TEST(ReadFileChecked, RefusesFoldersDevicesLoopsAndLargeFiles) {
  testing::ScopedTempDir dir;
  ExpectInputError([&] { ReadFileChecked(dir.path(), 100); }, {dir.path().string(), "folder"});
  ExpectInputError([] { ReadFileChecked("/dev/zero", 100); }, {"/dev/zero", "not a regular file"});
  ExpectInputError([&] { ReadFileChecked(dir.path() / "missing", 100); },
                   {"missing", "does not exist"});
  const auto big = dir.WriteFile("big.txt", std::string(101, 'x'));
  ExpectInputError([&] { ReadFileChecked(big, 100); }, {"big.txt", "larger than the limit"});
  std::filesystem::create_symlink("loop_b", dir.path() / "loop_a");
  std::filesystem::create_symlink("loop_a", dir.path() / "loop_b");
  ExpectInputError([&] { ReadFileChecked(dir.path() / "loop_a", 100); },
                   {"loop_a", "loop of symbolic links"});
}

TEST(ReadFileChecked, ReadsAPipeOnlyUpToTheLimit) {
  testing::ScopedTempDir dir;
  const auto fifo = dir.path() / "fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // The writer blocks until the reader opens the pipe; its 4 kB (within the pipe's buffer, so
  // it never waits for the reader) are more than the 1000 byte limit.
  std::jthread writer([&] {
    std::FILE* out = std::fopen(fifo.c_str(), "w");
    if (out == nullptr) return;
    const std::string text(4096, 'x');
    std::fwrite(text.data(), 1, text.size(), out);
    std::fclose(out);
  });
  ExpectInputError([&] { ReadFileChecked(fifo, 1000); }, {"fifo", "larger than the limit"});
}

TEST(PhysicalMemoryBytes, IsKnownOnLinux) { EXPECT_GT(PhysicalMemoryBytes(), 1u << 20); }

}  // namespace
}  // namespace mgso
