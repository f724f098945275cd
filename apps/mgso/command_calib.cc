// mgso calib CAMERA_TXT [--image IN --output OUT]: reads a DSO camera.txt, prints the input
// camera and the undistorted pinhole camera it is rectified to, and optionally undistorts
// one image with it.

#include <cstdio>
#include <string>

#include "mgso/camera/camera_file.h"
#include "mgso/camera/undistorter.h"
#include "mgso/image/image_io.h"

#include "apps/mgso/commands.h"

namespace mgso::app {
namespace {

struct CalibArgs {
  std::string camera_file;
  std::string image;
  std::string output;
};

int RunCalib(const CalibArgs& args) {
  const CameraCalibration calibration = ReadDsoCameraFile(args.camera_file);
  const Undistorter undistorter(calibration.input, calibration.output, {}, args.camera_file);
  const PinholeCamera& out = undistorter.output();
  std::printf("input:  %s %dx%d [%s]\n", ModelName(calibration.input).c_str(),
              calibration.input.width, calibration.input.height,
              JoinParams(Params(calibration.input)).c_str());
  std::printf("output: Pinhole %dx%d [fx %.4f fy %.4f cx %.4f cy %.4f]%s\n", out.width, out.height,
              out.fx, out.fy, out.cx, out.cy, undistorter.is_identity() ? " (pass-through)" : "");
  if (!args.image.empty()) {
    const ImageRgb8 undistorted = undistorter.Undistort(ReadImageRgb(args.image));
    WriteImage(args.output, undistorted);
    std::printf("wrote %s\n", args.output.c_str());
  }
  return kExitOk;
}

}  // namespace

Command RegisterCalibCommand(CLI::App& app) {
  auto args = std::make_shared<CalibArgs>();
  CLI::App* sub = app.add_subcommand(
      "calib",
      "Read a DSO camera.txt, print the input and undistorted cameras, optionally "
      "undistort an image");
  sub->add_option("camera_file", args->camera_file, "DSO camera.txt")->required();
  auto* image = sub->add_option("--image", args->image, "image to undistort (input size)");
  sub->add_option("--output", args->output, "where to write the undistorted image")->needs(image);
  image->needs(sub->get_option("--output"));
  return {sub, [args] { return RunCalib(*args); }};
}

}  // namespace mgso::app
