#include "mgso/synth/sequence_writer.h"

#include <cmath>
#include <cstdio>
#include <future>
#include <sstream>
#include <system_error>
#include <vector>

#include "mgso/camera/camera_file.h"
#include "mgso/image/image_io.h"
#include "mgso/io/config.h"
#include "mgso/io/trajectory.h"
#include "mgso/synth/sequence.h"
#include "mgso/util/error.h"

namespace mgso::synth {
namespace fs = std::filesystem;
namespace {

constexpr const char* kConfigFile = "synth_config.yaml";

// Everything a synth run may write, for replacing a previous output.
const std::vector<std::string>& OwnedEntries() {
  static const std::vector<std::string> entries = {
      kConfigFile,    "rgb",       "depth",     "images",          "results",    "rgb.txt",
      "depth.txt",    "times.txt", "traj.txt",  "groundtruth.txt", "camera.txt", "pcalib.txt",
      "vignette.png", "image_2",   "calib.txt", "poses.txt"};
  return entries;
}

// Timestamps and exposure times with 6 decimals (TUM's and DSO's files).
std::string FixedSix(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6f", value);
  return buffer;
}
// A zero-padded frame number.
std::string Padded(int value, int digits) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%0*d", digits, value);
  return buffer;
}

void CreateFolder(const fs::path& path) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec) throw InputError(path.string(), "cannot create folder: " + ec.message());
}

// Relative paths of frame i's colour and depth images in the layout.
struct FramePaths {
  std::string rgb;
  std::string depth;
};

FramePaths PathsOf(const std::string& format, int index, double timestamp) {
  if (format == "tum") {
    const std::string stamp = FixedSix(timestamp);
    return {"rgb/" + stamp + ".png", "depth/" + stamp + ".png"};
  }
  if (format == "dso") {
    const std::string id = Padded(index, 5);
    return {"images/" + id + ".png", "depth/" + id + ".png"};
  }
  if (format == "kitti") return {"image_2/" + Padded(index, 6) + ".png", ""};  // no depth
  const std::string id = Padded(index, 6);
  return {"results/frame" + id + ".jpg", "results/depth" + id + ".png"};
}

void WriteFrame(const fs::path& folder, const std::string& format, const SynthFrame& frame) {
  const FramePaths paths = PathsOf(format, frame.index, frame.timestamp);
  WriteImage(folder / paths.rgb, frame.rgb);
  if (paths.depth.empty()) return;
  const double scale = format == "replica" ? kReplicaDepthScale : kTumDepthScale;
  WriteImage(folder / paths.depth, EncodeDepth(frame.depth, scale));
}

std::string TumIndex(const SequenceGenerator& generator, const std::string& what, bool depth) {
  std::ostringstream out;
  out << "# " << what << "\n";
  out << "# file: 'mgso synth " << generator.options().scene << " seed " << generator.options().seed
      << "'\n";
  out << "# timestamp filename\n";
  for (const io::TimedPose& pose : generator.ground_truth()) {
    const FramePaths paths = PathsOf("tum", 0, pose.timestamp);
    out << FixedSix(pose.timestamp) << " " << (depth ? paths.depth : paths.rgb) << "\n";
  }
  return out.str();
}

std::string DsoTimes(const SequenceGenerator& generator) {
  std::ostringstream out;
  for (int i = 0; i < generator.size(); ++i) {
    out << Padded(i, 5) << " " << FixedSix(generator.ground_truth()[i].timestamp) << " "
        << FixedSix(generator.ExposureMs(i)) << "\n";
  }
  return out.str();
}

// KITTI: one timestamp per line.
std::string KittiTimes(const SequenceGenerator& generator) {
  std::ostringstream out;
  for (const io::TimedPose& pose : generator.ground_truth())
    out << FixedSix(pose.timestamp) << "\n";
  return out.str();
}

// KITTI calib.txt: P0..P3 = K [I | 0] (one camera; a real KITTI P2 carries its offset from
// camera 0 in the last column), exact to the last bit.
std::string KittiCalibration(const PinholeCamera& k) {
  char row[256];
  std::snprintf(row, sizeof(row), "%.17g 0 %.17g 0 0 %.17g %.17g 0 0 0 1 0", k.fx, k.cx, k.fy,
                k.cy);
  std::string out;
  for (int i = 0; i < 4; ++i) out += "P" + std::to_string(i) + ": " + row + "\n";
  return out;
}

// KITTI poses.txt: world_from_cam as a row-major 3×4 per line.
std::string KittiPoses(const SequenceGenerator& generator) {
  std::ostringstream out;
  char buffer[64];
  for (const io::TimedPose& pose : generator.ground_truth()) {
    const Mat4d m = pose.world_from_cam.matrix();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        std::snprintf(buffer, sizeof(buffer), "%.17g", m(r, c));
        out << buffer << (r == 2 && c == 3 ? "\n" : " ");
      }
    }
  }
  return out.str();
}

std::string ReplicaTrajectory(const SequenceGenerator& generator) {
  std::ostringstream out;
  char buffer[64];
  for (const io::TimedPose& pose : generator.ground_truth()) {
    const Mat4d m = pose.world_from_cam.matrix();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        std::snprintf(buffer, sizeof(buffer), "%.17g", m(r, c));
        out << buffer << (r == 3 && c == 3 ? "\n" : " ");
      }
    }
  }
  return out.str();
}

std::string InverseResponseLine(const std::vector<double>& g) {
  std::string line;
  char buffer[32];
  for (const double v : g) {
    std::snprintf(buffer, sizeof(buffer), "%s%.9g", line.empty() ? "" : " ", v);
    line += buffer;
  }
  return line + "\n";
}

}  // namespace

ImageU16 EncodeDepth(const ImageF& depth_m, double scale) {
  ImageU16 out(depth_m.width(), depth_m.height());
  for (int y = 0; y < out.height(); ++y) {
    for (int x = 0; x < out.width(); ++x) {
      const double v = std::round(scale * static_cast<double>(depth_m(x, y)));
      out(x, y) = v > 0.0 && v <= 65535.0 ? static_cast<std::uint16_t>(v) : 0;
    }
  }
  return out;
}

void PrepareOutputFolder(const fs::path& folder) {
  std::error_code ec;
  const fs::file_status status = fs::status(folder, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status)) throw InputError(folder.string(), "exists and is not a folder");
    if (!fs::is_empty(folder, ec)) {
      if (!fs::exists(folder / kConfigFile)) {
        throw InputError(folder.string(),
                         "exists, is not empty and is not a previous 'mgso synth' output (it has "
                         "no synth_config.yaml); choose a new or empty folder");
      }
      for (const std::string& entry : OwnedEntries()) {
        fs::remove_all(folder / entry, ec);
        if (ec) {
          throw InputError((folder / entry).string(),
                           "cannot remove the previous output: " + ec.message());
        }
      }
    }
  }
  CreateFolder(folder);
}

void WriteSequence(const fs::path& folder, const SynthOptions& options,
                   const ProgressCallback& progress, std::shared_ptr<const RenderCache> cache) {
  options.Validate();
  PrepareOutputFolder(folder);
  const SequenceGenerator generator(options, std::move(cache));
  const SynthOptions& resolved = generator.options();
  const std::string& format = resolved.format;
  io::WriteTextFileAtomic(folder / kConfigFile,
                          "# Effective options of 'mgso synth' (this file marks the folder as its "
                          "output).\n" +
                              io::OptionsToYaml(resolved));
  if (format == "tum") {
    CreateFolder(folder / "rgb");
    CreateFolder(folder / "depth");
  } else if (format == "dso") {
    CreateFolder(folder / "images");
    CreateFolder(folder / "depth");
  } else if (format == "kitti") {
    CreateFolder(folder / "image_2");
  } else {
    CreateFolder(folder / "results");
  }

  // Encoding and writing frame i overlaps rendering frame i + 1.
  std::future<void> pending;
  for (int i = 0; i < generator.size(); ++i) {
    SynthFrame frame = generator.RenderFrame(i);
    if (pending.valid()) pending.get();
    pending = std::async(std::launch::async, [&folder, &format, f = std::move(frame)] {
      WriteFrame(folder, format, f);
    });
    if (progress) progress(i, generator.size());
  }
  if (pending.valid()) pending.get();
  if (progress) progress(generator.size(), generator.size());

  const PinholeCamera& k = generator.camera();
  CameraCalibration calibration;
  calibration.input.model =
      PinholeModel<double>(PinholeModel<double>::ParamsVector(k.fx, k.fy, k.cx, k.cy));
  calibration.input.width = k.width;
  calibration.input.height = k.height;
  calibration.output = UndistortSpec::None(k.width, k.height);
  // KITTI's own calib.txt is the calibration there (written below).
  if (format != "kitti") WriteDsoCameraFile((folder / "camera.txt").string(), calibration);
  const PhotometricOptions& photometric = resolved.photometric;
  if (photometric.response) {
    io::WriteTextFileAtomic(folder / "pcalib.txt",
                            InverseResponseLine(generator.photometric().InverseResponse()));
  }
  if (photometric.vignette) {
    WriteImage(folder / "vignette.png", generator.photometric().VignetteImage());
  }
  const std::string header = "ground truth of 'mgso synth' scene " + resolved.scene + " seed " +
                             std::to_string(resolved.seed) + " (world_from_cam)";
  if (format == "replica") {
    io::WriteTextFileAtomic(folder / "traj.txt", ReplicaTrajectory(generator));
  } else if (format == "kitti") {
    io::WriteTextFileAtomic(folder / "calib.txt", KittiCalibration(k));
    io::WriteTextFileAtomic(folder / "poses.txt", KittiPoses(generator));
    io::WriteTextFileAtomic(folder / "times.txt", KittiTimes(generator));
  } else {
    io::WriteTumTrajectory(folder / "groundtruth.txt", generator.ground_truth(), header);
    if (format == "tum") {
      io::WriteTextFileAtomic(folder / "depth.txt", TumIndex(generator, "depth maps", true));
      io::WriteTextFileAtomic(folder / "rgb.txt", TumIndex(generator, "color images", false));
    } else {
      io::WriteTextFileAtomic(folder / "times.txt", DsoTimes(generator));
    }
  }
}

}  // namespace mgso::synth
