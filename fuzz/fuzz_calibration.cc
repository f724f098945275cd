// Calibration files: DSO camera.txt and EuRoC sensor.yaml.

#include "mgso/camera/camera_file.h"
#include "mgso/io/euroc_files.h"

#include "fuzz/fuzz_targets.h"
#include "fuzz/fuzz_util.h"

namespace mgso::fuzz {

int FuzzCameraTxt(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = FreshScratchFolder("camera") / "camera.txt";
  WriteFile(path, data, size);
  ExpectOnlyInputErrors([&] { ReadDsoCameraFile(path.string()); });
  return 0;
}

int FuzzEurocSensor(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = FreshScratchFolder("euroc_sensor") / "sensor.yaml";
  WriteFile(path, data, size);
  ExpectOnlyInputErrors([&] { io::ReadEurocCameraSensor(path); });
  ExpectOnlyInputErrors([&] { io::ReadEurocSensorExtrinsics(path); });
  return 0;
}

}  // namespace mgso::fuzz
