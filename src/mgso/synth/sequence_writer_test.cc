#include "mgso/synth/sequence_writer.h"

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "mgso/camera/camera_file.h"
#include "mgso/image/image_io.h"
#include "mgso/io/config.h"
#include "mgso/io/text_lines.h"
#include "mgso/io/trajectory.h"
#include "mgso/synth/sequence.h"
#include "mgso/testing/synth_test_util.h"
#include "mgso/testing/temp_dir.h"

namespace mgso::synth {
namespace {

namespace fs = std::filesystem;

SynthOptions TinySequence(const std::string& format) {
  SynthOptions options;
  options.format = format;
  options.frames = 3;
  options.width = 64;
  options.height = 48;
  options.seed = 9;
  options.threads = 2;
  options.quality = testing::FastQuality();
  options.render.supersampling = 2;
  return options;
}

std::string Read(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

std::vector<io::TextLine> DataLines(const fs::path& path) { return io::SplitDataLines(Read(path)); }

int CountFiles(const fs::path& folder) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(folder)) n += entry.is_regular_file() ? 1 : 0;
  return n;
}

void ExpectDepthEncodes(const ImageF& depth, const ImageU16& stored, double scale) {
  ASSERT_TRUE(stored.SameSize(depth));
  int valid = 0;
  for (int y = 0; y < depth.height(); ++y) {
    for (int x = 0; x < depth.width(); ++x) {
      const double z = depth(x, y);
      ASSERT_EQ(stored(x, y), static_cast<std::uint16_t>(std::lround(scale * z))) << x << " " << y;
      valid += stored(x, y) > 0 ? 1 : 0;
    }
  }
  EXPECT_EQ(valid, depth.width() * depth.height());  // a closed room: every pixel has depth
}

void ExpectCameraFile(const fs::path& path, const PinholeCamera& expected) {
  const CameraCalibration calibration = ReadDsoCameraFile(path.string());
  EXPECT_TRUE(IsPinhole(calibration.input));
  EXPECT_EQ(calibration.input.width, expected.width);
  EXPECT_EQ(calibration.input.height, expected.height);
  const Eigen::Vector4d k = Intrinsics(calibration.input);
  EXPECT_DOUBLE_EQ(k[0], expected.fx);
  EXPECT_DOUBLE_EQ(k[1], expected.fy);
  EXPECT_DOUBLE_EQ(k[2], expected.cx);
  EXPECT_DOUBLE_EQ(k[3], expected.cy);
  EXPECT_EQ(calibration.output.mode, UndistortSpec::Mode::kNone);
}

TEST(SequenceWriter, TumLayout) {
  mgso::testing::ScopedTempDir dir;
  const fs::path out = dir.path() / "tum";
  const SynthOptions options = TinySequence("tum");
  int calls = 0;
  WriteSequence(out, options, [&](int, int total) {
    EXPECT_EQ(total, 3);
    ++calls;
  });
  EXPECT_EQ(calls, 4);  // after each frame, and once at the end
  for (const char* name :
       {"rgb.txt", "depth.txt", "groundtruth.txt", "camera.txt", "synth_config.yaml"}) {
    EXPECT_TRUE(fs::exists(out / name)) << name;
  }
  EXPECT_FALSE(fs::exists(out / "pcalib.txt"));
  EXPECT_FALSE(fs::exists(out / "vignette.png"));
  const auto rgb = DataLines(out / "rgb.txt");
  const auto depth = DataLines(out / "depth.txt");
  ASSERT_EQ(rgb.size(), 3u);
  ASSERT_EQ(depth.size(), 3u);
  EXPECT_EQ(rgb[0].text, "1.000000 rgb/1.000000.png");
  EXPECT_EQ(rgb[1].text, "1.033333 rgb/1.033333.png");
  EXPECT_EQ(depth[2].text, "1.066667 depth/1.066667.png");
  EXPECT_EQ(Read(out / "rgb.txt").substr(0, 2), "# ");
  EXPECT_EQ(CountFiles(out / "rgb"), 3);
  EXPECT_EQ(CountFiles(out / "depth"), 3);

  // The files hold exactly what the generator renders in memory.
  const SequenceGenerator generator(options);
  const std::vector<io::TimedPose> truth = io::ReadTumTrajectory(out / "groundtruth.txt");
  ASSERT_EQ(truth.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const SynthFrame frame = generator.RenderFrame(i);
    EXPECT_NEAR(truth[i].timestamp, frame.timestamp, 1e-9);
    EXPECT_LT((truth[i].world_from_cam.translation() - frame.world_from_cam.translation()).norm(),
              1e-7);
    const ImageRgb8 stored = ReadImageRgb(out / ("rgb/" + rgb[i].text.substr(0, 8) + ".png"));
    EXPECT_TRUE(std::equal(stored.data(), stored.data() + stored.num_values(), frame.rgb.data()));
    ExpectDepthEncodes(frame.depth,
                       ReadImageU16(out / ("depth/" + depth[i].text.substr(0, 8) + ".png")),
                       kTumDepthScale);
  }
  ExpectCameraFile(out / "camera.txt", generator.camera());
  EXPECT_DOUBLE_EQ(generator.camera().fx, 50.0);  // 500 · 64 / 640
  EXPECT_DOUBLE_EQ(generator.camera().cx, 31.5);

  // The effective options read back into the same options.
  SynthOptions loaded;
  io::LoadOptionsYaml(out / "synth_config.yaml", loaded);
  EXPECT_EQ(FlattenOptions(loaded), FlattenOptions(options.Resolved()));
}

TEST(SequenceWriter, DsoLayoutWithPhotometricCalibration) {
  mgso::testing::ScopedTempDir dir;
  const fs::path out = dir.path() / "dso";
  SynthOptions options = TinySequence("dso");
  options.photometric.exposure_changes = true;
  options.photometric.response = true;
  options.photometric.vignette = true;
  WriteSequence(out, options);
  EXPECT_EQ(CountFiles(out / "images"), 3);
  EXPECT_TRUE(fs::exists(out / "images/00000.png"));
  EXPECT_TRUE(fs::exists(out / "images/00002.png"));
  EXPECT_TRUE(fs::exists(out / "depth/00001.png"));
  const auto times = DataLines(out / "times.txt");
  ASSERT_EQ(times.size(), 3u);
  const SequenceGenerator generator(options);
  for (int i = 0; i < 3; ++i) {
    const auto tokens = io::SplitTokens(times[i].text);
    ASSERT_EQ(tokens.size(), 3u);
    EXPECT_EQ(tokens[0], i == 0 ? "00000" : i == 1 ? "00001" : "00002");
    EXPECT_NEAR(std::stod(tokens[2]), generator.ExposureMs(i), 1e-6);
  }
  EXPECT_EQ(io::ReadTumTrajectory(out / "groundtruth.txt").size(), 3u);
  ExpectCameraFile(out / "camera.txt", generator.camera());
  // DSO's photometric calibration files.
  const auto pcalib = DataLines(out / "pcalib.txt");
  ASSERT_EQ(pcalib.size(), 1u);
  const auto g = io::ParseNumbers(pcalib[0], "pcalib.txt");
  ASSERT_EQ(g.size(), 256u);
  for (int v = 1; v < 256; ++v) EXPECT_GT(g[v], g[v - 1]);
  const ImageU16 vignette = ReadImageU16(out / "vignette.png");
  EXPECT_EQ(vignette.width(), 64);
  EXPECT_EQ(vignette.height(), 48);
  EXPECT_GT(vignette(32, 24), vignette(0, 0));
  ExpectDepthEncodes(generator.RenderFrame(1).depth, ReadImageU16(out / "depth/00001.png"),
                     kTumDepthScale);
}

TEST(SequenceWriter, ReplicaLayout) {
  mgso::testing::ScopedTempDir dir;
  const fs::path out = dir.path() / "replica";
  const SynthOptions options = TinySequence("replica");
  WriteSequence(out, options);
  EXPECT_EQ(CountFiles(out / "results"), 6);
  EXPECT_TRUE(fs::exists(out / "results/frame000000.jpg"));
  EXPECT_TRUE(fs::exists(out / "results/depth000002.png"));
  const auto traj = DataLines(out / "traj.txt");
  ASSERT_EQ(traj.size(), 3u);
  const SequenceGenerator generator(options);
  for (int i = 0; i < 3; ++i) {
    const auto m = io::ParseNumbers(traj[i], "traj.txt");
    ASSERT_EQ(m.size(), 16u);
    const Mat4d expected = generator.ground_truth()[i].world_from_cam.matrix();
    for (int k = 0; k < 16; ++k) EXPECT_NEAR(m[k], expected(k / 4, k % 4), 1e-12);
  }
  ExpectDepthEncodes(generator.RenderFrame(2).depth, ReadImageU16(out / "results/depth000002.png"),
                     kReplicaDepthScale);
  ExpectCameraFile(out / "camera.txt", generator.camera());
  const ImageRgb8 jpeg = ReadImageRgb(out / "results/frame000001.jpg");
  EXPECT_EQ(jpeg.width(), 64);
}

TEST(SequenceWriter, KittiLayout) {
  mgso::testing::ScopedTempDir dir;
  const fs::path out = dir.path() / "kitti";
  const SynthOptions options = TinySequence("kitti");
  WriteSequence(out, options);
  EXPECT_EQ(CountFiles(out / "image_2"), 3);
  EXPECT_TRUE(fs::exists(out / "image_2/000002.png"));
  EXPECT_FALSE(fs::exists(out / "camera.txt"));  // calib.txt is the calibration
  const SequenceGenerator generator(options);
  const PinholeCamera& k = generator.camera();
  const auto calib = DataLines(out / "calib.txt");
  ASSERT_EQ(calib.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const std::string label = "P" + std::to_string(i) + ":";
    ASSERT_EQ(calib[i].text.rfind(label, 0), 0u) << calib[i].text;
    io::TextLine numbers = calib[i];
    numbers.text = numbers.text.substr(label.size());
    const auto p = io::ParseNumbers(numbers, "calib.txt");
    const std::vector<double> expected = {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
    EXPECT_EQ(p, expected);  // exact: %.17g
  }
  const auto times = DataLines(out / "times.txt");
  const auto poses = DataLines(out / "poses.txt");
  ASSERT_EQ(times.size(), 3u);
  ASSERT_EQ(poses.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(io::ParseNumbers(times[i], "times.txt").at(0),
                generator.ground_truth()[i].timestamp, 1e-6);
    const auto m = io::ParseNumbers(poses[i], "poses.txt");
    ASSERT_EQ(m.size(), 12u);
    const Mat4d expected = generator.ground_truth()[i].world_from_cam.matrix();
    for (int e = 0; e < 12; ++e) EXPECT_EQ(m[e], expected(e / 4, e % 4));
  }
}

TEST(SequenceWriter, RefusesFoldersItDidNotWrite) {
  mgso::testing::ScopedTempDir dir;
  dir.WriteFile("mine/notes.txt", "keep me");
  EXPECT_THROW(WriteSequence(dir.path() / "mine", TinySequence("tum")), InputError);
  EXPECT_TRUE(fs::exists(dir.path() / "mine/notes.txt"));
  dir.WriteFile("file", "x");
  EXPECT_THROW(PrepareOutputFolder(dir.path() / "file"), InputError);
}

TEST(SequenceWriter, ReplacesItsOwnPreviousOutput) {
  mgso::testing::ScopedTempDir dir;
  const fs::path out = dir.path() / "seq";
  SynthOptions options = TinySequence("dso");
  options.frames = 4;
  WriteSequence(out, options);
  EXPECT_EQ(CountFiles(out / "images"), 4);
  std::ofstream(out / "notes.txt") << "not ours";
  options.frames = 2;
  WriteSequence(out, options);
  // No stale frames from the longer run (DSO reads every file of images/).
  EXPECT_EQ(CountFiles(out / "images"), 2);
  EXPECT_EQ(DataLines(out / "times.txt").size(), 2u);
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
}

TEST(SequenceWriter, DepthEncodingRoundsAndMarksTheUnrepresentable) {
  ImageF depth(4, 1);
  depth(0, 0) = 1.23456f;
  depth(1, 0) = 0.0f;
  depth(2, 0) = 20.0f;  // beyond 65535 / 5000 = 13.1 m
  depth(3, 0) = 13.1f;
  const ImageU16 encoded = EncodeDepth(depth, kTumDepthScale);
  EXPECT_EQ(encoded(0, 0), 6173);
  EXPECT_EQ(encoded(1, 0), 0);
  EXPECT_EQ(encoded(2, 0), 0);
  EXPECT_EQ(encoded(3, 0), 65500);
}

TEST(SynthOptions, ValidatesNamesAndSizes) {
  SynthOptions options;
  EXPECT_NO_THROW(options.Validate());
  options.scene = "garage";
  EXPECT_THROW(options.Validate(), InputError);
  options = {};
  options.format = "bundler";
  EXPECT_THROW(options.Validate(), InputError);
  options = {};
  options.frames = 0;
  EXPECT_THROW(options.Validate(), InputError);
  options = {};
  ApplyOverrides(options,
                 {"camera.fx=400", "trajectory.max_speed_m_s=0.3", "photometric.response=true"});
  EXPECT_DOUBLE_EQ(options.Camera().fx, 400.0);
  EXPECT_DOUBLE_EQ(options.Camera().fy, 400.0);
  EXPECT_DOUBLE_EQ(options.trajectory.max_speed_m_s, 0.3);
  EXPECT_TRUE(options.photometric.response);
}

}  // namespace
}  // namespace mgso::synth
