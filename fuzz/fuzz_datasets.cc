// The lists of dataset folders: EuRoC data.csv and pose CSVs, TUM rgb.txt / depth.txt,
// Replica traj.txt, DSO times.txt. Each target builds a small dataset folder around the
// fuzzed file (placeholder images: opening a dataset only checks that they exist) and opens
// it as `mgso` does.

#include "mgso/io/dataset.h"
#include "mgso/io/dataset_options.h"
#include "mgso/io/dso_dataset.h"
#include "mgso/io/euroc_dataset.h"
#include "mgso/io/euroc_files.h"
#include "mgso/io/replica_dataset.h"
#include "mgso/io/tum_dataset.h"

#include "fuzz/fuzz_targets.h"
#include "fuzz/fuzz_util.h"

namespace mgso::fuzz {
namespace {

constexpr const char* kCameraTxt = "Pinhole 500 500 319.5 239.5 0\n640 480\ncrop\n640 480\n";

constexpr const char* kEurocSensorYaml =
    "%YAML:1.0\n"
    "T_BS:\n  cols: 4\n  rows: 4\n"
    "  data: [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]\n"
    "rate_hz: 20\nresolution: [752, 480]\ncamera_model: pinhole\n"
    "intrinsics: [458.654, 457.296, 367.215, 248.375]\n"
    "distortion_model: radial-tangential\n"
    "distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n";

constexpr const char* kEurocDataCsv =
    "#timestamp [ns],filename\n"
    "1403715273262142976,1403715273262142976.png\n"
    "1403715273312143104,1403715273312143104.png\n";

constexpr const char* kTumGroundTruth =
    "1305031102.1 1.3 0.6 1.6 0.65 0.61 -0.29 -0.33\n"
    "1305031102.2 1.3 0.6 1.6 0.65 0.61 -0.29 -0.33\n";

// Opens the dataset and reads every frame's metadata (not the placeholder images).
void OpenAndPeek(std::unique_ptr<io::Dataset> (*open)(const std::filesystem::path&,
                                                      const io::DatasetOptions&),
                 const std::filesystem::path& folder) {
  ExpectOnlyInputErrors([&] {
    const std::unique_ptr<io::Dataset> dataset = open(folder, io::DatasetOptions{});
    const int n = dataset->size().value_or(0);
    for (int i = 0; i < n; ++i) dataset->PeekFrame(i);
  });
}

}  // namespace

int FuzzEurocCsv(const std::uint8_t* data, std::size_t size) {
  const std::string text = AsString(data, size);
  ExpectOnlyInputErrors([&] { io::ParseEurocPoseCsv(text, "fuzz.csv"); });

  // As the camera's image list.
  std::filesystem::path folder = FreshScratchFolder("euroc_images");
  WriteFile(folder / "mav0/cam0/sensor.yaml", kEurocSensorYaml);
  WriteFile(folder / "mav0/cam0/data.csv", text);
  WriteFile(folder / "mav0/cam0/data/1403715273262142976.png", "");
  WriteFile(folder / "mav0/cam0/data/1403715273312143104.png", "");
  OpenAndPeek(io::OpenEurocDataset, folder);

  // As the ground truth: the state estimate's CSV, then a cam0 ground-truth file at the root
  // (read only where there is no state estimate).
  for (const char* gt_file :
       {"mav0/state_groundtruth_estimate0/data.csv", "V101_GT_left_cam.txt"}) {
    folder = FreshScratchFolder("euroc_gt");
    WriteFile(folder / "mav0/cam0/sensor.yaml", kEurocSensorYaml);
    WriteFile(folder / "mav0/cam0/data.csv", kEurocDataCsv);
    WriteFile(folder / "mav0/cam0/data/1403715273262142976.png", "");
    WriteFile(folder / "mav0/cam0/data/1403715273312143104.png", "");
    WriteFile(folder / gt_file, text);
    OpenAndPeek(io::OpenEurocDataset, folder);
  }
  return 0;
}

int FuzzTumList(const std::uint8_t* data, std::size_t size) {
  // The folder's name gives the camera (freiburg1), as TUM's sequences are named.
  const std::filesystem::path folder = FreshScratchFolder("rgbd_dataset_freiburg1_fuzz");
  WriteFile(folder / "rgb.txt", data, size);
  WriteFile(folder / "depth.txt", data, size);
  WriteFile(folder / "groundtruth.txt", kTumGroundTruth);
  for (const char* name : {"rgb/1.png", "rgb/2.png", "depth/1.png", "depth/2.png"}) {
    WriteFile(folder / name, "");
  }
  OpenAndPeek(io::OpenTumDataset, folder);
  return 0;
}

int FuzzReplicaTraj(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path folder = FreshScratchFolder("replica");
  WriteFile(folder / "traj.txt", data, size);
  WriteFile(folder / "results/frame000000.jpg", "");
  WriteFile(folder / "results/frame000001.jpg", "");
  OpenAndPeek(io::OpenReplicaDataset, folder);
  return 0;
}

int FuzzDsoTimes(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path folder = FreshScratchFolder("dso");
  WriteFile(folder / "times.txt", data, size);
  WriteFile(folder / "camera.txt", kCameraTxt);
  WriteFile(folder / "images/00000.png", "");
  WriteFile(folder / "images/00001.png", "");
  OpenAndPeek(io::OpenDsoDataset, folder);
  return 0;
}

}  // namespace mgso::fuzz
