#pragma once
// Checked reading of the files a user names: a size limit and a file-type check before
// anything is read, so that `--config /dev/zero`, a folder or a huge file is an InputError
// naming the path instead of a hang or an allocation failure.

#include <cstdint>
#include <filesystem>
#include <string>

namespace mgso {

// Limits by kind of file. Settings files (config.yaml, camera.txt, pcalib.txt, sensor.yaml)
// are a few kB; lists and trajectories (rgb.txt, times.txt, groundtruth.txt) of a
// million frames are tens of MB.
inline constexpr std::uintmax_t kMaxSettingsFileBytes = std::uintmax_t{16} << 20;  // 16 MiB
inline constexpr std::uintmax_t kMaxTextFileBytes = std::uintmax_t{256} << 20;     // 256 MiB

// The machine's physical memory in bytes (sysconf), or 0 when unknown.
std::uintmax_t PhysicalMemoryBytes();
// The limit for data files read whole into memory (PLY maps and point clouds): half the
// physical memory (the parsed data needs about as much again), 4 GiB when that is unknown.
std::uintmax_t MaxInMemoryFileBytes();

// The whole content of `path`, which must be a regular file (or a pipe) of at most max_bytes.
// InputError naming the path: missing, a folder, a device, a symlink loop, too large, or
// unreadable. A pipe is read up to max_bytes + 1 bytes, never to its end.
std::string ReadFileChecked(const std::filesystem::path& path, std::uintmax_t max_bytes);

// Throws InputError naming `path` unless it is a regular file (or a pipe) of at most
// max_bytes; returns its size (0 for a pipe). For readers that open the file themselves.
std::uintmax_t CheckReadableFile(const std::filesystem::path& path, std::uintmax_t max_bytes);

}  // namespace mgso
