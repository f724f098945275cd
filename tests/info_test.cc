// `mgso info`: describes each dataset format from its files, and reports bad input with the
// file and line, exiting 1 (usage errors exit 2).

#include <gtest/gtest.h>

#include "mgso/image/image_io.h"
#include "mgso/testing/temp_dir.h"

#include "tests/run_command.h"

namespace mgso::testing {
namespace {

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A DSO folder: 3 grayscale 16×12 frames, a pinhole camera.txt, times.txt with exposures, a
// ground truth covering 2 of the frames and a depth image for one.
std::filesystem::path WriteDsoFolder(const ScopedTempDir& dir) {
  auto folder = dir.path() / "synthetic_room";
  dir.WriteFile("synthetic_room/camera.txt", "Pinhole 20 20 7.5 5.5 0\n16 12\nnone\n16 12\n");
  std::filesystem::create_directories(folder / "images");
  std::filesystem::create_directories(folder / "depth");
  for (int i = 0; i < 3; ++i) {
    WriteImage(folder / "images" / ("0000" + std::to_string(i) + ".png"),
               ImageU8(16, 12, static_cast<std::uint8_t>(50 * i)));
  }
  WriteImage(folder / "depth/00000.png", ImageU16(16, 12, 5000));
  dir.WriteFile("synthetic_room/times.txt", "0 10.0 5.0\n1 10.1 5.0\n2 10.2 5.0\n");
  dir.WriteFile("synthetic_room/groundtruth.txt", "10.0 0 0 0 0 0 0 1\n10.1 0.1 0 0 0 0 0 1\n");
  return folder;
}

TEST(Info, DescribesADsoFolder) {
  ScopedTempDir dir;
  const auto folder = WriteDsoFolder(dir);
  const auto result = RunMgso({"info", folder.string()});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (const std::string part :
       {"format       dso", "name         synthetic_room", "frames       3", "(0.200 s)",
        "grayscale", "camera       Pinhole 16x12 [20 20 7.5 5.5]", "pass-through",
        "response no, vignette no", "exposure     3/3 frames",
        "ground truth 2/3 frames with a pose", "depth        1/3 frames, 5000 per metre"}) {
    EXPECT_TRUE(Contains(result.output, part)) << "missing '" << part << "' in\n" << result.output;
  }
}

TEST(Info, OptionsAndCalibrationOverride) {
  ScopedTempDir dir;
  const auto folder = WriteDsoFolder(dir);
  const auto other = dir.WriteFile("other.txt", "Pinhole 33 33 7.5 5.5 0\n16 12\nnone\n16 12\n");
  const auto result = RunMgso({"info", folder.string(), "--calib", other.string(), "--set",
                               "dataset.gt_tolerance_s=0", "--set", "dataset.fps=5"});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_TRUE(Contains(result.output, "[33 33 7.5 5.5]")) << result.output;
  EXPECT_TRUE(Contains(result.output, "5 Hz nominal")) << result.output;
  // 10.1 in times.txt and groundtruth.txt are the same double: still associated at 0 s.
  EXPECT_TRUE(Contains(result.output, "2/3 frames with a pose")) << result.output;
}

TEST(Info, DescribesTheRealEurocSample) {
  const auto root = SharedDataDir() / "euroc_v101_micro";
  if (!std::filesystem::is_directory(root / "mav0")) GTEST_SKIP() << "no EuRoC sample at " << root;
  const auto result = RunMgso({"info", root.string()});
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (const std::string part :
       {"format       euroc", "frames       95", "(4.700 s)", "20 Hz nominal",
        "camera       RadTan 752x480 [458.654 457.296 367.215 248.375", "(crop)",
        "74/95 frames with a pose", "V101_GT_left_cam_micro.txt", "depth        no"}) {
    EXPECT_TRUE(Contains(result.output, part)) << "missing '" << part << "' in\n" << result.output;
  }
}

TEST(Info, BadInputExitsOneNamingFileAndLine) {
  ScopedTempDir dir;
  const auto folder = WriteDsoFolder(dir);
  dir.WriteFile("synthetic_room/times.txt", "0 10.0\n1 nan?\n2 10.2\n");
  auto result = RunMgso({"info", folder.string()});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_TRUE(Contains(result.output, "times.txt:2")) << result.output;

  result = RunMgso({"info", (dir.path() / "nowhere").string()});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_TRUE(Contains(result.output, "nowhere")) << result.output;

  result = RunMgso({"info", dir.path().string()});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_TRUE(Contains(result.output, "unknown dataset layout")) << result.output;
}

TEST(Info, BadOptionsExitOne) {
  ScopedTempDir dir;
  const auto folder = WriteDsoFolder(dir);
  auto result = RunMgso({"info", folder.string(), "--set", "dataset.no_such_option=1"});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_TRUE(Contains(result.output, "no_such_option")) << result.output;

  result = RunMgso({"info", folder.string(), "--format", "bundler"});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_TRUE(Contains(result.output, "bundler")) << result.output;
  // A known format that does not fit the folder says what it lacks.
  result = RunMgso({"info", folder.string(), "--format", "kitti"});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_TRUE(Contains(result.output, "image_0/")) << result.output;
}

TEST(Info, UsageErrorsExitTwo) {
  EXPECT_EQ(RunMgso({"info"}).exit_code, 2);
  EXPECT_EQ(RunMgso({"info", "a", "--no-such-flag"}).exit_code, 2);
  const auto help = RunMgso({"info", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_TRUE(Contains(help.output, "--calib")) << help.output;
}

}  // namespace
}  // namespace mgso::testing
