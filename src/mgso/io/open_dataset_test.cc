#include "mgso/io/open_dataset.h"

#include <gtest/gtest.h>

#include "mgso/io/config.h"
#include "mgso/testing/dataset_test_util.h"
#include "mgso/testing/temp_dir.h"
#include "mgso/util/options.h"

namespace mgso::io {
namespace {

using testing::ExpectInputError;
using testing::PinholeCameraText;
using testing::WritePatternImage;

class OpenDatasetTest : public ::testing::Test {
 protected:
  std::filesystem::path Folder(const std::string& name) {
    auto path = dir_.path() / name;
    std::filesystem::create_directories(path);
    return path;
  }
  ::mgso::testing::ScopedTempDir dir_;
};

TEST_F(OpenDatasetTest, DetectsEachLayout) {
  std::filesystem::create_directories(Folder("euroc") / "mav0/cam0");
  EXPECT_EQ(DetectFormat(dir_.path() / "euroc"), "euroc");
  EXPECT_EQ(DetectFormat(dir_.path() / "euroc/mav0"), "euroc");
  dir_.WriteFile("tum/rgb.txt", "");
  EXPECT_EQ(DetectFormat(dir_.path() / "tum"), "tum");
  std::filesystem::create_directories(Folder("replica") / "results");
  dir_.WriteFile("replica/traj.txt", "");
  EXPECT_EQ(DetectFormat(dir_.path() / "replica"), "replica");
  std::filesystem::create_directories(Folder("dso") / "images");
  EXPECT_EQ(DetectFormat(dir_.path() / "dso"), "dso");
  dir_.WriteFile("dso_zip/images.zip", "");
  EXPECT_EQ(DetectFormat(dir_.path() / "dso_zip"), "dso");
  EXPECT_EQ(DetectFormat(dir_.WriteFile("clip.MP4", "")), "video");
  EXPECT_EQ(DetectFormat("/dev/video0"), "camera");
}

TEST_F(OpenDatasetTest, UnknownLayoutsSayWhatWasLookedFor) {
  const auto empty = Folder("nothing");
  ExpectInputError([&] { DetectFormat(empty); },
                   {"nothing", "mav0", "rgb.txt", "traj.txt", "images", "--format"});
  ExpectInputError([&] { DetectFormat(dir_.path() / "missing"); }, {"missing", "does not exist"});
  ExpectInputError([&] { DetectFormat(dir_.WriteFile("notes.txt", "")); }, {"notes.txt", "video"});
  ExpectInputError([&] { OpenDataset(empty); }, {"nothing"});
}

TEST_F(OpenDatasetTest, FormatOptionForcesAReader) {
  const auto folder = Folder("seq");
  dir_.WriteFile("seq/camera.txt", PinholeCameraText(8, 6));
  WritePatternImage(folder / "images/0.png", 8, 6, 0);
  EXPECT_EQ(OpenDataset(folder)->info().format, "dso");
  DatasetOptions options;
  options.format = "tum";
  ExpectInputError([&] { OpenDataset(folder, options); }, {"rgb.txt"});
  options.format = "replica";
  ExpectInputError([&] { OpenDataset(folder, options); }, {"results"});
  options.format = "euroc";
  ExpectInputError([&] { OpenDataset(folder, options); }, {"mav0"});
}

TEST_F(OpenDatasetTest, OptionsAreValidatedAndSettable) {
  DatasetOptions options;
  EXPECT_NO_THROW(options.Validate());
  SetOption(options, "gt_tolerance_s", "0.005", "--set");
  SetOption(options, "format", "euroc", "--set");
  EXPECT_EQ(options.gt_tolerance_s, 0.005);
  EXPECT_EQ(options.format, "euroc");
  EXPECT_NE(OptionsToYaml(options).find("gt_tolerance_s: 0.005"), std::string::npos);

  options.format = "bundler";  // not a format MGSO reads
  ExpectInputError([&] { options.Validate(); }, {"format", "bundler", "kitti"});
  options.format = "auto";
  options.gt_tolerance_s = -1;
  ExpectInputError([&] { options.Validate(); }, {"gt_tolerance_s"});
  options.gt_tolerance_s = 0.02;
  options.fps = -5;
  ExpectInputError([&] { OpenDataset(dir_.path(), options); }, {"fps"});
}

}  // namespace
}  // namespace mgso::io
