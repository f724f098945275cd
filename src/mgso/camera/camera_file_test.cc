#include "mgso/camera/camera_file.h"

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "mgso/testing/expect_error.h"
#include "mgso/testing/temp_dir.h"
#include "mgso/util/error.h"

namespace mgso {
namespace {

class CameraFileTest : public ::testing::Test {
 protected:
  CameraCalibration Read(const std::string& contents) {
    return ReadDsoCameraFile(dir_.WriteFile("camera.txt", contents).string());
  }

  // The file must be rejected with an InputError at `line` whose message names the file,
  // the line, and contains `fragment`.
  void ExpectError(const std::string& contents, int line, const std::string& fragment) {
    const std::string path = dir_.WriteFile("bad_camera.txt", contents).string();
    try {
      ReadDsoCameraFile(path);
      ADD_FAILURE() << "accepted:\n" << contents;
    } catch (const InputError& error) {
      const std::string message = error.what();
      EXPECT_EQ(error.source(), path);
      EXPECT_EQ(error.line(), line) << message;
      EXPECT_NE(message.find("bad_camera.txt:" + std::to_string(line) + ":"), std::string::npos)
          << message;
      EXPECT_NE(message.find(fragment), std::string::npos) << message;
    }
  }

  std::string ReadText(const std::string& path) {
    std::ifstream file(path);
    std::stringstream text;
    text << file.rdbuf();
    return text.str();
  }

  testing::ScopedTempDir dir_;
};

void ExpectParams(const Camera& camera, const std::string& name, int width, int height,
                  const std::vector<double>& params) {
  EXPECT_EQ(ModelName(camera), name);
  EXPECT_EQ(camera.width, width);
  EXPECT_EQ(camera.height, height);
  const std::vector<double> actual = Params(camera);
  ASSERT_EQ(actual.size(), params.size()) << name;
  for (std::size_t i = 0; i < params.size(); ++i) {
    EXPECT_NEAR(actual[i], params[i], 1e-9 * std::max(1.0, std::abs(params[i])))
        << name << " parameter " << i;
  }
}

TEST_F(CameraFileTest, AbsoluteRadTanWithCrop) {
  const CameraCalibration c = Read(
      "RadTan 458.654 457.296 367.215 248.375 -0.28340811 0.07395907 0.00019359 1.76187114e-05\n"
      "752 480\ncrop\n640 480\n");
  ExpectParams(c.input, "RadTan", 752, 480,
               {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359,
                1.76187114e-05, 0.0});
  EXPECT_EQ(c.output, UndistortSpec::Crop(640, 480));
}

TEST_F(CameraFileTest, RelativeIntrinsicsAreScaledByTheImageSize) {
  // K = (fx·w, fy·h, cx·w − 0.5, cy·h − 0.5) with the input size on line 1.
  const CameraCalibration c =
      Read("RadTan 0.6 0.9 0.49 0.52 -0.28 0.07 0.0002 0.00002\n752 480\nnone\n752 480\n");
  ExpectParams(c.input, "RadTan", 752, 480,
               {451.2, 432.0, 367.98, 249.1, -0.28, 0.07, 0.0002, 0.00002, 0.0});
  EXPECT_EQ(c.output, UndistortSpec::None(752, 480));
}

TEST_F(CameraFileTest, TumMonoStyleFovWithRelativeOutput) {
  // The camera.txt of TUM monoVO: prefix-less FOV and relative output intrinsics, which use
  // the output size (line 4): fx = 0.4·640, cx = 0.5·640 − 0.5.
  const CameraCalibration c = Read(
      "0.535719308086809 0.669566858850269 0.493248545285398 0.500408664348414 "
      "0.897966326944875\n1280 1024\n0.4 0.53 0.5 0.5 0\n640 480\n");
  ExpectParams(c.input, "FOV", 1280, 1024,
               {0.535719308086809 * 1280, 0.669566858850269 * 1024, 0.493248545285398 * 1280 - 0.5,
                0.500408664348414 * 1024 - 0.5, 0.897966326944875});
  EXPECT_EQ(c.output.mode, UndistortSpec::Mode::kIntrinsics);
  EXPECT_EQ(c.output.width, 640);
  EXPECT_EQ(c.output.height, 480);
  EXPECT_DOUBLE_EQ(c.output.fx, 256.0);
  EXPECT_DOUBLE_EQ(c.output.fy, 254.4);
  EXPECT_DOUBLE_EQ(c.output.cx, 319.5);
  EXPECT_DOUBLE_EQ(c.output.cy, 239.5);
}

TEST_F(CameraFileTest, AbsoluteOutputIntrinsics) {
  const CameraCalibration c =
      Read("Pinhole 500 500 320 240 0\n640 480\n300 301 319.5 239.5 0\n640 480\n");
  EXPECT_EQ(c.output, UndistortSpec::Intrinsics(640, 480, 300.0, 301.0, 319.5, 239.5));
}

TEST_F(CameraFileTest, EveryModelPrefix) {
  ExpectParams(Read("Pinhole 500 501 320 240 0\n640 480\ncrop\n640 480\n").input, "Pinhole", 640,
               480, {500, 501, 320, 240});
  ExpectParams(Read("FOV 500 501 320 240 0.9\n640 480\ncrop\n640 480\n").input, "FOV", 640, 480,
               {500, 501, 320, 240, 0.9});
  ExpectParams(Read("RadTan 500 501 320 240 0.1 0.2 0.3 0.4\n640 480\ncrop\n640 480\n").input,
               "RadTan", 640, 480, {500, 501, 320, 240, 0.1, 0.2, 0.3, 0.4, 0.0});
  ExpectParams(Read("RadTan 517.3 516.5 318.6 255.3 0.2624 -0.9531 -0.0054 0.0026 1.1633\n640 480\n"
                    "crop\n640 480\n")
                   .input,
               "RadTan", 640, 480,
               {517.3, 516.5, 318.6, 255.3, 0.2624, -0.9531, -0.0054, 0.0026, 1.1633});
  ExpectParams(
      Read("EquiDistant 190 191 254 256 0.01 0.02 0.03 0.04\n512 512\ncrop\n512 512\n").input,
      "EquiDistant", 512, 512, {190, 191, 254, 256, 0.01, 0.02, 0.03, 0.04});
  ExpectParams(
      Read("KannalaBrandt 190 191 254 256 0.01 0.02 0.03 0.04\n512 512\ncrop\n512 512\n").input,
      "EquiDistant", 512, 512, {190, 191, 254, 256, 0.01, 0.02, 0.03, 0.04});
  // Case-insensitive names and modes, CRLF line ends and extra blanks.
  const CameraCalibration c = Read("  pinhole\t500 501 320 240 0 \r\n640 480\r\nCROP\r\n640 480");
  ExpectParams(c.input, "Pinhole", 640, 480, {500, 501, 320, 240});
  EXPECT_EQ(c.output, UndistortSpec::Crop(640, 480));
}

TEST_F(CameraFileTest, PrefixlessForms) {
  ExpectParams(Read("500 501 320 240 0.1 0.2 0.3 0.4\n640 480\ncrop\n640 480\n").input, "RadTan",
               640, 480, {500, 501, 320, 240, 0.1, 0.2, 0.3, 0.4, 0.0});
  ExpectParams(Read("500 501 320 240 0\n640 480\ncrop\n640 480\n").input, "Pinhole", 640, 480,
               {500, 501, 320, 240});
  ExpectParams(Read("500 501 320 240 0.85\n640 480\ncrop\n640 480\n").input, "FOV", 640, 480,
               {500, 501, 320, 240, 0.85});
}

TEST_F(CameraFileTest, MalformedFilesNameFileAndLine) {
  const std::string rest = "\n752 480\ncrop\n640 480\n";
  const std::string model = "RadTan 458.654 457.296 367.215 248.375 -0.28 0.07 0.0002 0.00002";
  // Line 1.
  ExpectError("RadTan 458.654 457.296 367.215" + rest, 1, "got 3 values");
  ExpectError("EquiDistant 1 2 3 4 5 6 7" + rest, 1, "EquiDistant fx fy cx cy k1 k2 k3 k4");
  ExpectError("Pinhole 500 500 320 240" + rest, 1, "Pinhole fx fy cx cy 0");
  ExpectError("Pinhole 500 500 320 240 0.5" + rest, 1, "must be 0");
  ExpectError("RadTan 458.654 457.296 abc 248.375 -0.28 0.07 0.0002 0.00002" + rest, 1,
              "'abc' (value 3) is not a finite number");
  ExpectError("RadTan -458.654 457.296 367.215 248.375 -0.28 0.07 0.0002 0.00002" + rest, 1,
              "focal lengths must be positive");
  ExpectError("FOV 500 0 320 240 0.9" + rest, 1, "focal lengths must be positive");
  ExpectError("FOV 500 500 320 240 -0.9" + rest, 1, "omega");
  ExpectError("FOV 500 500 320 240 3.2" + rest, 1, "omega");
  ExpectError("DoubleSphere 500 500 320 240 0.5 0.6" + rest, 1,
              "unknown camera model 'DoubleSphere'");
  ExpectError("500 500 320 240 0.5 0.6" + rest, 1, "got 6");
  ExpectError("500 500 320 240 nan" + rest, 1, "not a finite number");
  // Line 2.
  ExpectError(model + "\n752\ncrop\n640 480\n", 2, "in_w in_h");
  ExpectError(model + "\n752 -480\ncrop\n640 480\n", 2, "must be positive");
  ExpectError(model + "\n752 480.5\ncrop\n640 480\n", 2, "'480.5' is not an integer");
  ExpectError(model + "\n752 480 1\ncrop\n640 480\n", 2, "got 3 values");
  // Line 3.
  ExpectError(model + "\n752 480\nfull\n640 480\n", 3, "'full' is not supported");
  ExpectError(model + "\n752 480\ncropp\n640 480\n", 3, "unknown output mode 'cropp'");
  ExpectError(model + "\n752 480\n300 300 319.5 239.5\n640 480\n", 3, "got 4 numbers");
  ExpectError(model + "\n752 480\n300 300 319.5 239.5 0.1\n640 480\n", 3, "must be 0");
  ExpectError(model + "\n752 480\n-0.4 0.5 0.5 0.5 0\n640 480\n", 3,
              "focal lengths must be positive");
  ExpectError(model + "\n752 480\n300 x 319.5 239.5 0\n640 480\n", 3, "'x' (value 2)");
  // Line 4.
  ExpectError(model + "\n752 480\ncrop\n0 480\n", 4, "must be positive");
  ExpectError(model + "\n752 480\ncrop\nwide 480\n", 4, "'wide' is not an integer");
  ExpectError(model + "\n752 480\nnone\n640 480\n", 4, "output mode 'none'");
  // Missing and empty lines.
  ExpectError("", 1, "missing line 1");
  ExpectError(model + "\n752 480\n", 3, "missing line 3 (the file has 2)");
  ExpectError(model + "\n752 480\ncrop\n", 4, "missing line 4");
  ExpectError(model + "\n\ncrop\n640 480\n", 2, "empty line");
  // Absurd values: fx=1e300 tracked 0 frames without a word; 10^6 x 10^6 pixels cannot be
  // allocated.
  ExpectError("Pinhole 1e300 500 320 240 0\n752 480\ncrop\n640 480\n", 1,
              "focal lengths fx=1e+300 fy=500 are not those of a 752x480 image");
  ExpectError("Pinhole 500 0.5 320 240 0\n752 480\ncrop\n640 480\n", 1, "not those of");
  ExpectError(model + "\n1000000 1000000\ncrop\n640 480\n", 2, "each side must be in [1, 65536]");
  ExpectError(model + "\n60000 60000\ncrop\n640 480\n", 2, "more than 268435456 pixels");
}

TEST_F(CameraFileTest, UnreadableFile) {
  const std::string path = (dir_.path() / "missing.txt").string();
  try {
    ReadDsoCameraFile(path);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.source(), path);
    EXPECT_EQ(error.line(), 0);
    EXPECT_NE(std::string(error.what()).find("does not exist"), std::string::npos);
  }
  // /dev/zero never ends (it hung, growing 400 MB/s), a folder is no file.
  ::mgso::testing::ExpectInputError([] { ReadDsoCameraFile("/dev/zero"); },
                                    {"/dev/zero", "not a regular file"});
  ::mgso::testing::ExpectInputError([&] { ReadDsoCameraFile(dir_.path().string()); },
                                    {"is a folder"});
}

TEST_F(CameraFileTest, WriteThenReadRoundTrips) {
  const std::vector<Camera> cameras = {
      {*MakeCameraModel("Pinhole", std::vector<double>{500.1, 501.2, 320.3, 240.4}), 640, 480},
      {*MakeCameraModel("FOV", std::vector<double>{685.7, 685.6, 630.9, 511.9, 0.897966}), 1280,
       1024},
      {*MakeCameraModel("RadTan",
                        std::vector<double>{458.654, 457.296, 367.215, 248.375, -0.28340811,
                                            0.07395907, 0.00019359, 1.76187114e-05}),
       752, 480},
      {*MakeCameraModel("RadTan", std::vector<double>{517.3, 516.5, 318.6, 255.3, 0.2624, -0.9531,
                                                      -0.0054, 0.0026, 1.1633}),
       640, 480},
      {*MakeCameraModel("EquiDistant",
                        std::vector<double>{190.978, 190.973, 254.932, 256.897, 0.0034823894,
                                            0.00071509686, -0.0020532361, 0.00020293673}),
       512, 512},
  };
  for (const Camera& camera : cameras) {
    for (const UndistortSpec& output :
         {UndistortSpec::Crop(camera.width / 2, camera.height / 2),
          UndistortSpec::None(camera.width, camera.height),
          UndistortSpec::Intrinsics(640, 480, 300.25, 301.5, 319.5, 239.75)}) {
      const std::string path = (dir_.path() / "written.txt").string();
      WriteDsoCameraFile(path, {camera, output});
      const CameraCalibration back = ReadDsoCameraFile(path);
      ExpectParams(back.input, ModelName(camera), camera.width, camera.height, Params(camera));
      EXPECT_EQ(back.output.mode, output.mode);
      EXPECT_EQ(back.output.width, output.width);
      EXPECT_EQ(back.output.height, output.height);
      EXPECT_NEAR(back.output.fx, output.fx, 1e-9);
      EXPECT_NEAR(back.output.fy, output.fy, 1e-9);
      EXPECT_NEAR(back.output.cx, output.cx, 1e-9);
      EXPECT_NEAR(back.output.cy, output.cy, 1e-9);
    }
  }
}

TEST_F(CameraFileTest, WrittenFileIsInDsoForm) {
  const std::string path = (dir_.path() / "dso.txt").string();
  const Camera camera{*MakeCameraModel("RadTan", std::vector<double>{458.5, 457.25, 367.5, 248.5,
                                                                     -0.25, 0.0625, 0.5, 0.125}),
                      752, 480};
  // Line 3 relative, as DSO reads it: fx/w, fy/h, (cx + 0.5)/w, (cy + 0.5)/h.
  WriteDsoCameraFile(path, {camera, UndistortSpec::Intrinsics(640, 480, 320, 240, 319.5, 239.5)});
  EXPECT_EQ(ReadText(path),
            "RadTan 458.5 457.25 367.5 248.5 -0.25 0.0625 0.5 0.125\n752 480\n0.5 0.5 0.5 0.5 0\n"
            "640 480\n");
  const Camera pinhole{*MakeCameraModel("Pinhole", std::vector<double>{500, 500, 320, 240}), 640,
                       480};
  WriteDsoCameraFile(path, {pinhole, UndistortSpec::Crop(320, 240)});
  EXPECT_EQ(ReadText(path), "Pinhole 500 500 320 240 0\n640 480\ncrop\n320 240\n");
  WriteDsoCameraFile(path, {pinhole, UndistortSpec::None(640, 480)});
  EXPECT_EQ(ReadText(path), "Pinhole 500 500 320 240 0\n640 480\nnone\n640 480\n");
}

}  // namespace
}  // namespace mgso
