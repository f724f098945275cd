#pragma once
// The output folder of a run (`mgso run`, `odometry`, `train`), owned by this process for
// the life of the object:
// - created if missing (an error naming the path if it cannot be: a file in the way, no
//   permission, a name too long);
// - refused while another running mgso owns it: an exclusive lock (flock) on
//   ".mgso.lock" in the folder, which the kernel releases when its owner exits or is
//   killed, so a stale lock never blocks; the owner's pid is written in it for the message;
// - cleared of what an earlier run left: the hidden temporaries of killed writers, and
//   every output name a run writes (kRunOutputs), so that nothing of an earlier run is
//   presented as this one's (by `mgso eval report`, for one). Other files are left alone.

#include <filesystem>
#include <span>
#include <string_view>

namespace mgso::system {

// The files and folders `mgso run`, `odometry`, `train` and `eval report` write into a run
// folder.
std::span<const std::string_view> RunOutputNames();

class OutputFolder {
 public:
  // Throws InputError naming the folder when it cannot be created or another process owns
  // it. Clears the earlier run's outputs once owned.
  explicit OutputFolder(const std::filesystem::path& path);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int lock_fd_ = -1;
};

}  // namespace mgso::system
