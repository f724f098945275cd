#include "mgso/util/progress.h"

#include <cstdio>

#include <gtest/gtest.h>

namespace mgso {
namespace {

TEST(Progress, LineShowsCountRateAndEta) {
  ProgressReporter::Options options;
  options.enabled = false;
  ProgressReporter progress("odometry", 300, options, stderr);
  const std::string line = progress.FormatLine(120, 4.0, "kf 12");
  EXPECT_NE(line.find("120/300 frames (40%)"), std::string::npos) << line;
  EXPECT_NE(line.find("30.0/s"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA 6s"), std::string::npos) << line;
  EXPECT_NE(line.find("| kf 12"), std::string::npos) << line;
}

TEST(Progress, UnknownTotalShowsElapsed) {
  ProgressReporter::Options options;
  options.enabled = false;
  options.unit = "iterations";
  ProgressReporter progress("train", std::nullopt, options, stderr);
  const std::string line = progress.FormatLine(50, 125.0, "");
  EXPECT_NE(line.find("50 iterations"), std::string::npos) << line;
  EXPECT_NE(line.find("2m05s"), std::string::npos) << line;
}

TEST(Progress, QuietWhenNotATerminal) {
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  {
    ProgressReporter progress("run", 10, {}, file);
    EXPECT_FALSE(progress.enabled());
    progress.Update(5);
  }
  EXPECT_EQ(std::ftell(file), 0L);
  {
    ProgressReporter::Options forced;
    forced.enabled = true;
    forced.min_interval_s = 0;
    ProgressReporter progress("run", 10, forced, file);
    progress.Update(5);
  }
  EXPECT_GT(std::ftell(file), 0L);
  std::fclose(file);
}

}  // namespace
}  // namespace mgso
