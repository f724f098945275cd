// The inputs users bring, end to end through `mgso odometry` and `mgso info`: a KITTI-layout
// copy of a synthetic sequence, the same frames as a plain image folder with --intrinsics,
// and as an MJPEG video; each tracks as the TUM layout of the same frames does.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "mgso/camera/camera_file.h"
#include "mgso/io/dataset_files.h"
#include "mgso/io/trajectory.h"
#include "mgso/testing/temp_dir.h"

#include "tests/run_command.h"

namespace mgso::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 45;
// The synthetic TUM layout's first timestamp; the image folder and the video start at 0.
constexpr double kTumStart = 1.0;

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream file(path);
  return nlohmann::json::parse(file);
}

// "fx,fy,cx,cy" of a camera.txt, exactly.
std::string IntrinsicsArgument(const fs::path& camera_txt) {
  const Eigen::Vector4d k = Intrinsics(ReadDsoCameraFile(camera_txt.string()).input);
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), "%.17g,%.17g,%.17g,%.17g", k[0], k[1], k[2], k[3]);
  return buffer;
}

class InputFormats : public ::testing::Test {
 protected:
  // The same 45 frames (320×240) in the TUM and the KITTI layout, the TUM one tracked.
  static void SetUpTestSuite() {
    dir_ = new ScopedTempDir();
    for (const char* format : {"tum", "kitti"}) {
      const auto result =
          RunMgso({"synth", (dir_->path() / format).string(), "--format", format, "--frames",
                   std::to_string(kFrames), "--width", "320", "--height", "240"});
      ASSERT_EQ(result.exit_code, 0) << result.output;
    }
    tum_run_ = Odometry({(dir_->path() / "tum").string()}, "tum_run");
    // The ground truth on the clock of inputs without timestamps (frame i at i / 30).
    std::vector<io::TimedPose> shifted =
        io::ReadTumTrajectory(dir_->path() / "tum/groundtruth.txt");
    for (io::TimedPose& pose : shifted) pose.timestamp -= kTumStart;
    io::WriteTumTrajectory(dir_->path() / "gt_from_zero.txt", shifted);
  }
  static void TearDownTestSuite() { delete dir_; }

  // `mgso odometry ARGS --deterministic` into OUT; its metrics.
  static nlohmann::json Odometry(std::vector<std::string> args, const std::string& out) {
    args.insert(args.begin(), "odometry");
    args.push_back("--output");
    args.push_back((dir_->path() / out).string());
    args.push_back("--deterministic");
    const auto result = RunMgso(args);
    EXPECT_EQ(result.exit_code, 0) << result.output;
    return ReadJson(dir_->path() / out / "metrics.json");
  }
  static fs::path Path(const std::string& name) { return dir_->path() / name; }

  static ScopedTempDir* dir_;
  static nlohmann::json tum_run_;
};
ScopedTempDir* InputFormats::dir_ = nullptr;
nlohmann::json InputFormats::tum_run_;

TEST_F(InputFormats, KittiLayoutTracksAsTheTumLayoutOfTheSameFrames) {
  const nlohmann::json kitti = Odometry({Path("kitti").string()}, "kitti_run");
  EXPECT_EQ(kitti["format"], "kitti");
  EXPECT_EQ(kitti["frames"], kFrames);
  EXPECT_EQ(kitti["ate_frames"], tum_run_["ate_frames"]);
  // Same images, the same camera from calib.txt, the same timestamps and ground truth from
  // times.txt and poses.txt: the same trajectory, so the same ATE.
  EXPECT_NEAR(kitti["ate_rmse_m"].get<double>(), tum_run_["ate_rmse_m"].get<double>(), 1e-9);
  EXPECT_LT(tum_run_["ate_percent_of_path"].get<double>(), 5.0);
  const auto a = io::ReadTumTrajectory(Path("kitti_run/trajectory.txt"));
  const auto b = io::ReadTumTrajectory(Path("tum_run/trajectory.txt"));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].timestamp, b[i].timestamp, 1e-9);
    EXPECT_LT((a[i].world_from_cam.translation() - b[i].world_from_cam.translation()).norm(), 1e-9);
  }

  // What `mgso run` would use, as `mgso info` prints it.
  const auto info = RunMgso({"info", Path("kitti").string()});
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("format       kitti"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("calib.txt"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("pass-through"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("ground truth 45/45 frames"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("poses.txt"), std::string::npos) << info.output;
}

TEST_F(InputFormats, KittiErrorsNameTheFileAndLine) {
  const fs::path bad = Path("kitti_bad");
  fs::create_directories(bad);
  fs::copy(Path("kitti"), bad, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::ofstream(bad / "calib.txt") << "P0: 1 0 2 0 0 1 2 0 0 0 1 0\nP1: 1 0 2\n";
  const auto result = RunMgso({"odometry", bad.string(), "--output", Path("bad_run").string()});
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.output.find("calib.txt"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find(":2"), std::string::npos) << result.output;
}

TEST_F(InputFormats, ImageFolderWithIntrinsicsTracksAsTheTumLayout) {
  const fs::path folder = Path("phone_frames");
  fs::create_directories(folder);
  for (const fs::path& image : io::ListImageFiles(Path("kitti/image_2"))) {
    fs::copy_file(image, folder / image.filename());
  }
  const std::string intrinsics = IntrinsicsArgument(Path("tum/camera.txt"));
  const nlohmann::json run =
      Odometry({folder.string(), "--intrinsics", intrinsics, "--fps", "30", "--set",
                "dataset.ground_truth=" + Path("gt_from_zero.txt").string()},
               "images_run");
  EXPECT_EQ(run["format"], "images");
  EXPECT_EQ(run["frames"], kFrames);
  EXPECT_EQ(run["ate_frames"], tum_run_["ate_frames"]);
  EXPECT_NEAR(run["ate_rmse_m"].get<double>(), tum_run_["ate_rmse_m"].get<double>(), 1e-9);

  // Without a camera the error says what to give.
  const auto missing = RunMgso({"odometry", folder.string(), "--output", Path("x").string()});
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("--intrinsics"), std::string::npos) << missing.output;
  // --fov when nothing is known: `info` shows the camera it implies.
  const auto info = RunMgso({"info", folder.string(), "--fov", "90", "--fps", "15"});
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("format       images"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("Pinhole 320x240 [160 160 159.5 119.5]"), std::string::npos)
      << info.output;
  EXPECT_NE(info.output.find("15 Hz nominal"), std::string::npos) << info.output;
}

TEST_F(InputFormats, MjpegVideoTracksWithTheContainersTimestamps) {
  const fs::path video = Path("walk.avi");
  {
    cv::VideoWriter writer(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                           cv::Size(320, 240));
    ASSERT_TRUE(writer.isOpened()) << "OpenCV cannot write MJPG .avi here";
    for (const fs::path& image : io::ListImageFiles(Path("kitti/image_2"))) {
      writer.write(cv::imread(image.string(), cv::IMREAD_COLOR));
    }
  }
  const std::string intrinsics = IntrinsicsArgument(Path("tum/camera.txt"));
  const nlohmann::json run = Odometry({video.string(), "--intrinsics", intrinsics, "--set",
                                       "dataset.ground_truth=" + Path("gt_from_zero.txt").string()},
                                      "video_run");
  EXPECT_EQ(run["format"], "video");
  EXPECT_EQ(run["frames"], kFrames);
  EXPECT_EQ(run["lost"], 0);
  // Every tracked frame found its ground-truth pose at the container's timestamps (i / 30 s).
  EXPECT_EQ(run["ate_frames"], tum_run_["ate_frames"]);
  // JPEG at OpenCV's default quality changes the images a little, not the trajectory much
  // (measured: 0.44 % of the path against the TUM layout's 0.26 %; with the ground truth one
  // frame off, 2.8 %).
  EXPECT_LT(run["ate_percent_of_path"].get<double>(),
            2.0 * tum_run_["ate_percent_of_path"].get<double>() + 0.2);

  // --fps overrides the container's rate and timestamps: frame i at i / 10 s.
  const auto info = RunMgso({"info", video.string(), "--intrinsics", intrinsics, "--fps", "10"});
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("at 10 Hz"), std::string::npos) << info.output;
  Odometry({video.string(), "--intrinsics", intrinsics, "--fps", "10"}, "video_10hz");
  const auto slow = io::ReadTumTrajectory(Path("video_10hz/trajectory.txt"));
  const auto container = io::ReadTumTrajectory(Path("video_run/trajectory.txt"));
  ASSERT_GT(slow.size(), 30u);
  ASSERT_EQ(slow.size(), container.size());
  for (std::size_t i = 0; i < slow.size(); ++i) {
    // The container's times are i / 30 s (to its millisecond clock).
    EXPECT_NEAR(slow[i].timestamp, 3.0 * container[i].timestamp, 3e-3) << i;
    EXPECT_NEAR(slow[i].timestamp * 10.0, std::round(slow[i].timestamp * 10.0), 1e-6) << i;
  }
}

}  // namespace
}  // namespace mgso::testing
