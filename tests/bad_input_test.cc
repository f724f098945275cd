// Bad input and bad options from the command line (docs/reliability.md, "Bad inputs and
// faults tried"): each gets a message naming the file or option and the problem, exit 1 for
// bad input and 2 for a bad option, never a crash, a hang or an "internal error". Every case
// fails before any frame is processed, on a 3-frame 32×24 dataset written here.

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/image/image_io.h"
#include "mgso/testing/temp_dir.h"

#include "tests/run_command.h"

namespace mgso::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 32;
constexpr int kHeight = 24;
constexpr const char* kCamera = "Pinhole 30 30 15.5 11.5 0\n32 24\nnone\n32 24\n";

// A TUM RGB-D folder: 3 frames, camera.txt, a ground truth for each frame.
fs::path WriteTumFolder(const ScopedTempDir& dir, const std::string& name = "seq") {
  const fs::path folder = dir.path() / name;
  fs::create_directories(folder / "rgb");
  std::string list;
  std::string truth;
  for (int i = 0; i < 3; ++i) {
    ImageRgb8 image(kWidth, kHeight);
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        for (int c = 0; c < 3; ++c) image(x, y, c) = static_cast<std::uint8_t>(7 * x + 5 * y + i);
      }
    }
    const std::string t = std::to_string(1 + i) + ".0";
    WriteImage(folder / "rgb" / (t + ".png"), image);
    list += t + " rgb/" + t + ".png\n";
    truth += t + " " + std::to_string(0.1 * i) + " 0 0 0 0 0 1\n";
  }
  dir.WriteFile(name + "/rgb.txt", list);
  dir.WriteFile(name + "/groundtruth.txt", truth);
  dir.WriteFile(name + "/camera.txt", kCamera);
  return folder;
}

// Runs mgso and expects `exit_code` with every part in its output, and no crash message.
void ExpectFailure(const std::vector<std::string>& args, int exit_code,
                   const std::vector<std::string>& parts) {
  const CommandResult result = RunMgso(args);
  std::string command = "mgso";
  for (const std::string& arg : args) command += " " + arg.substr(0, 80);
  EXPECT_EQ(result.exit_code, exit_code) << command << "\n" << result.output;
  for (const std::string& part : parts) {
    EXPECT_NE(result.output.find(part), std::string::npos)
        << command << ": output lacks '" << part << "'\n"
        << result.output;
  }
  EXPECT_EQ(result.output.find("internal error"), std::string::npos) << command;
}

// 65537 threads crashed in ThreadPool's destructor, losing the outputs.
TEST(BadInput, ThreadCountsAreBounded) {
  ScopedTempDir dir;
  const fs::path seq = WriteTumFolder(dir);
  const std::string out = (dir.path() / "out").string();
  ExpectFailure(
      {"run", seq.string(), "-o", out, "--set", "mapping.trainer.render.num_threads=65537"}, 1,
      {"mapping.trainer.render.num_threads", "[0, 256]"});
  ExpectFailure({"train", seq.string(), "-o", out, "--set", "splat.render.num_threads=70000"}, 1,
                {"splat.render.num_threads", "[0, 256]"});
  ExpectFailure({"synth", (dir.path() / "synth").string(), "--threads", "100000"}, 2,
                {"--threads", "from 0 to 256"});
}

// /dev/zero hung with memory growing 400 MB/s; a folder as --config was silently ignored.
TEST(BadInput, TextInputsMustBeRegularFilesOfBoundedSize) {
  ScopedTempDir dir;
  const fs::path seq = WriteTumFolder(dir);
  const std::string out = (dir.path() / "out").string();
  ExpectFailure({"run", seq.string(), "-o", out, "--config", "/dev/zero"}, 1,
                {"/dev/zero", "not a regular file"});
  ExpectFailure({"info", seq.string(), "--calib", "/dev/zero"}, 1,
                {"/dev/zero", "not a regular file"});
  ExpectFailure({"eval", "ate", "/dev/zero", (seq / "groundtruth.txt").string()}, 1,
                {"/dev/zero", "not a regular file"});
  ExpectFailure({"run", seq.string(), "-o", out, "--config", dir.path().string()}, 1,
                {dir.path().string(), "is a folder"});
}

TEST(BadInput, RpeDeltaBeyondIntIsRefused) {
  ScopedTempDir dir;
  const std::string truth = (WriteTumFolder(dir) / "groundtruth.txt").string();
  ExpectFailure({"eval", "rpe", truth, truth, "--delta", "2147483648"}, 1,
                {"eval.rpe_delta", "2147483647"});
}

// Each was accepted with exit 0 (an empty or untracked run), hung, or failed an internal check.
TEST(BadInput, AbsurdValuesAreRefused) {
  ScopedTempDir dir;
  const fs::path seq = WriteTumFolder(dir);
  const std::string out = (dir.path() / "out").string();
  const fs::path huge_focal =
      dir.WriteFile("f.txt", "Pinhole 1e300 30 15.5 11.5 0\n32 24\nnone\n32 24\n");
  ExpectFailure({"info", seq.string(), "--calib", huge_focal.string()}, 1,
                {"f.txt:1", "fx=1e+300"});
  ExpectFailure({"odometry", seq.string(), "-o", out, "--set", "first_frame=50"}, 1,
                {"first_frame", "has 3 frames"});
  for (const std::string fps : {"0", "-1", "1e-9"}) {
    ExpectFailure({"run", seq.string(), "-o", out, "--fps", fps}, 2, {"--fps", "0.01 to 10000"});
  }
  ExpectFailure({"train", seq.string(), "-o", out, "--scale", "0.001"}, 2, {"--scale"});
  ExpectFailure({"train", seq.string(), "-o", out, "--scale", "0.125", "--iterations", "1"}, 1,
                {"option scale", "4x3"});
  ExpectFailure({"run", seq.string(), "-o", out, "--final-iterations", "-5"}, 2,
                {"--final-iterations", "non-negative"});
}

// A 3DGS map with a NaN opacity was rendered and scored; a point cloud with a NaN vertex
// became NaN Gaussians; a 5- and a 7-number line passed as two 6-number ones.
TEST(BadInput, NonFiniteOrMalformedPlyVerticesAreRefused) {
  ScopedTempDir dir;
  const fs::path seq = WriteTumFolder(dir);
  std::string header = "ply\nformat ascii 1.0\nelement vertex 1\n";
  for (const char* name : {"x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0",
                           "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"}) {
    header += std::string("property float ") + name + "\n";
  }
  header += "end_header\n";
  const fs::path map = dir.WriteFile("map.ply", header + "0 0 1 0 0 0 nan -3 -3 -3 1 0 0 0\n");
  ExpectFailure({"eval", "render", seq.string(), "--map", map.string()}, 1,
                {"map.ply", "vertex 0", "opacity"});
  const std::string cloud_header =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "end_header\n";
  const fs::path split = dir.WriteFile("split.ply", cloud_header + "1 2 3 4 5\n6 7 8 9 10 11 12\n");
  const std::string out = (dir.path() / "out").string();
  ExpectFailure({"train", seq.string(), "-o", out, "--init", split.string()}, 1,
                {"split.ply:11", "vertex 0 has 5 values for 6 properties"});
  const fs::path big = dir.WriteFile("big.ply",
                                     "ply\nformat binary_little_endian 1.0\nelement vertex "
                                     "1000000000000\nproperty float x\nproperty float y\nproperty "
                                     "float z\nend_header\n");
  ExpectFailure({"train", seq.string(), "-o", out, "--init", big.string()}, 1,
                {"big.ply", "shorter than its 1000000000000 vertices"});
}

// Path mistakes were "internal error: filesystem error", a symlink loop "no camera.txt", a
// 1e308 position "collinear poses", and binary bytes went raw into the message.
TEST(BadInput, PathAndContentErrorsBlameTheRightThing) {
  ScopedTempDir dir;
  const fs::path seq = WriteTumFolder(dir);
  const fs::path file = dir.WriteFile("some_file", "x");
  ExpectFailure({"odometry", seq.string(), "-o", file.string()}, 1, {"some_file", "not a folder"});
  ExpectFailure({"info", (dir.path() / std::string(300, 'n')).string()}, 1, {"File name too long"});
  const fs::path loop = WriteTumFolder(dir, "loop");
  fs::remove(loop / "camera.txt");
  fs::create_symlink("camera.txt", loop / "camera.txt");
  ExpectFailure({"info", loop.string()}, 1, {"camera.txt", "loop of symbolic links"});
  const fs::path far = dir.WriteFile("far.txt", "1.0 0 0 0 0 0 0 1\n2.0 1e308 0 0 0 0 0 1\n");
  ExpectFailure({"eval", "ate", far.string(), (seq / "groundtruth.txt").string()}, 1,
                {"far.txt:2", "position 1e+308"});
  const fs::path binary =
      dir.WriteFile("binary.txt", std::string("Pinhole 30 30 \x01\xff", 16) + std::string(1, '\0') +
                                      " 11.5 0\n32 24\nnone\n32 24\n");
  const CommandResult result = RunMgso({"calib", binary.string()});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_NE(result.output.find("'\\x01\\xff\\x00'"), std::string::npos) << result.output;
  EXPECT_EQ(result.output.find('\0'), std::string::npos);
}

// A calibration claiming 10^6 × 10^6 pixels is refused before anything is allocated for it.
TEST(BadInput, ImpossibleImageSizesAreRefused) {
  ScopedTempDir dir;
  const fs::path seq = WriteTumFolder(dir);
  const fs::path camera =
      dir.WriteFile("big.txt", "Pinhole 0.5 0.5 0.5 0.5 0\n1000000 1000000\ncrop\n640 480\n");
  ExpectFailure({"info", seq.string(), "--calib", camera.string()}, 1,
                {"big.txt:2", "1000000x1000000"});
}

}  // namespace
}  // namespace mgso::testing
