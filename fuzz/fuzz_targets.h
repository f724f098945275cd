#pragma once
// Fuzz targets for every parser a user's file reaches (docs/reliability.md, "Fuzzing").
//
// Each target takes arbitrary bytes and hands them to one parser, through its string entry
// point where it has one and through a scratch file (or a scratch dataset folder) where it
// only takes a path. Bad input must end in InputError, which the target catches; anything
// else (a crash, a sanitizer report, another exception escaping) is a bug. The same
// functions run under libFuzzer (fuzz/libfuzzer_main.cc, scripts/fuzz.sh) and, over the
// committed corpus and regressions, in the normal test suite (fuzz_regression_test.cc).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace mgso::fuzz {

int FuzzCameraTxt(const std::uint8_t* data, std::size_t size);       // DSO camera.txt
int FuzzEurocSensor(const std::uint8_t* data, std::size_t size);     // EuRoC sensor.yaml
int FuzzEurocCsv(const std::uint8_t* data, std::size_t size);        // EuRoC data.csv, pose CSV
int FuzzTumList(const std::uint8_t* data, std::size_t size);         // TUM rgb.txt / depth.txt
int FuzzReplicaTraj(const std::uint8_t* data, std::size_t size);     // Replica traj.txt
int FuzzTrajectory(const std::uint8_t* data, std::size_t size);      // TUM / segmented / EuRoC
int FuzzDsoTimes(const std::uint8_t* data, std::size_t size);        // DSO times.txt
int FuzzSplatPly(const std::uint8_t* data, std::size_t size);        // 3DGS map.ply
int FuzzPointCloudPly(const std::uint8_t* data, std::size_t size);   // points.ply
int FuzzConfigYaml(const std::uint8_t* data, std::size_t size);      // config.yaml
int FuzzOptionOverride(const std::uint8_t* data, std::size_t size);  // --set key=value
int FuzzZipArchive(const std::uint8_t* data, std::size_t size);      // images.zip
int FuzzImageDecode(const std::uint8_t* data, std::size_t size);     // PNG, JPEG, ...

struct FuzzTarget {
  std::string_view name;  // the folder under fuzz/corpus/ and fuzz/regressions/
  int (*run)(const std::uint8_t* data, std::size_t size);
};

// Every target, by name.
std::span<const FuzzTarget> AllFuzzTargets();

}  // namespace mgso::fuzz
