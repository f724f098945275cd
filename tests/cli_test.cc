// The command line's contract: help for every command, usage errors exit 2, bad input
// exits 1 with a message naming the file.

#include <gtest/gtest.h>

#include "mgso/testing/temp_dir.h"

#include "tests/run_command.h"

namespace mgso::testing {
namespace {

TEST(Cli, HelpListsCommands) {
  const auto result = RunMgso({"--help"});
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("calib"), std::string::npos) << result.output;
}

TEST(Cli, EveryCommandHasHelp) {
  for (const std::string command : {"calib", "info", "synth", "odometry", "train"}) {
    const auto result = RunMgso({command, "--help"});
    EXPECT_EQ(result.exit_code, 0) << command << ": " << result.output;
    EXPECT_NE(result.output.find("Usage"), std::string::npos) << result.output;
  }
}

TEST(Cli, UsageErrorsExitWithTwo) {
  EXPECT_EQ(RunMgso({}).exit_code, 2);
  EXPECT_EQ(RunMgso({"no-such-command"}).exit_code, 2);
  EXPECT_EQ(RunMgso({"calib", "--no-such-option"}).exit_code, 2);
  EXPECT_EQ(RunMgso({"--log-level", "loud", "calib", "x"}).exit_code, 1);
}

TEST(Cli, MalformedCameraFileNamesFileAndLine) {
  ScopedTempDir dir;
  const auto path =
      dir.WriteFile("camera.txt", "Pinhole -400 400 320 240 0\n640 480\ncrop\n640 480\n");
  const auto result = RunMgso({"calib", path.string()});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("camera.txt:1"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace mgso::testing
