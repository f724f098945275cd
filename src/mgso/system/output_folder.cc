#include "mgso/system/output_folder.h"

#include <array>
#include <cerrno>
#include <string>
#include <system_error>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "mgso/util/atomic_file.h"
#include "mgso/util/error.h"

namespace mgso::system {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kLockName = ".mgso.lock";

// `eval report` writes into report/ by default.
constexpr std::array<std::string_view, 10> kRunOutputs = {
    "config.yaml",  "trajectory.txt", "keyframes.txt", "tracking_latency.txt",
    "exposure.txt", "points.ply",     "map.ply",       "metrics.json",
    "renders",      "report"};

void CreateFolder(const fs::path& path) {
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec)) {
    throw InputError(path.string(), "is not a folder (the output folder must be one)");
  }
  fs::create_directories(path, ec);
  if (ec) {
    throw InputError(path.string(), "cannot be created as the output folder: " + ec.message());
  }
}

// The pid recorded by the lock's owner, or "" if unreadable.
std::string OwnerPid(int fd) {
  char buffer[32] = {};
  const ssize_t n = ::pread(fd, buffer, sizeof(buffer) - 1, 0);
  if (n <= 0) return "";
  std::string pid(buffer, static_cast<std::size_t>(n));
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.find_first_not_of("0123456789") == std::string::npos ? pid : "";
}

void ClearEarlierOutputs(const fs::path& folder) {
  RemoveStaleTemporaries(folder);
  for (std::string_view name : kRunOutputs) {
    std::error_code ec;
    fs::remove_all(folder / name, ec);
    if (ec) {
      throw InputError((folder / name).string(),
                       "an earlier run's output cannot be removed: " + ec.message());
    }
  }
}

}  // namespace

std::span<const std::string_view> RunOutputNames() { return kRunOutputs; }

OutputFolder::OutputFolder(const fs::path& path) : path_(path) {
  CreateFolder(path_);
  const fs::path lock = path_ / kLockName;
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) {
    throw InputError(path_.string(), "cannot be used as the output folder: " +
                                         std::generic_category().message(errno));
  }
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const std::string owner = OwnerPid(lock_fd_);
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw InputError(path_.string(), "is the output folder of another running mgso" +
                                         (owner.empty() ? std::string() : " (pid " + owner + ")") +
                                         "; wait for it or choose another --output");
  }
  // The pid is only for the message of a refused run; the lock holds without it.
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(lock_fd_, 0) == 0) (void)!::pwrite(lock_fd_, pid.data(), pid.size(), 0);
  try {
    ClearEarlierOutputs(path_);
  } catch (...) {
    ::close(lock_fd_);
    throw;
  }
}

OutputFolder::~OutputFolder() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock; the file stays (harmless)
}

}  // namespace mgso::system
