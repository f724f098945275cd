#include "mgso/util/atomic_file.h"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <string>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "mgso/util/error.h"

namespace mgso {
namespace {

constexpr std::string_view kTemporaryTag = ".tmp-";

std::string ErrnoText(int error) { return std::generic_category().message(error); }

// Closes a file descriptor when it goes out of scope.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd = -1) : fd_(fd) {}
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  int get() const { return fd_; }
  void Reset(int fd) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = fd;
  }
  // Closes now and reports a failure (a deferred write error shows up here on some file
  // systems).
  int Close() {
    const int result = ::close(fd_);
    fd_ = -1;
    return result;
  }

 private:
  int fd_;
};

void WriteAll(int fd, std::string_view bytes, const std::filesystem::path& path) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(path.string(), "write failed: " + ErrnoText(errno));
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

std::filesystem::path FolderOf(const std::filesystem::path& path) {
  const std::filesystem::path folder = path.parent_path();
  return folder.empty() ? std::filesystem::path(".") : folder;
}

// Makes the folder's entries (a rename) durable. Best effort: some file systems refuse
// fsync on a folder, and the rename itself has already happened.
void SyncFolder(const std::filesystem::path& folder) {
  FileDescriptor fd(::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (fd.get() >= 0) ::fsync(fd.get());
}

// An unnamed file in `folder`, or -1 where the file system has no O_TMPFILE.
int OpenUnnamed(const std::filesystem::path& folder) {
#ifdef O_TMPFILE
  return ::open(folder.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0644);
#else
  (void)folder;
  errno = EOPNOTSUPP;
  return -1;
#endif
}

}  // namespace

std::filesystem::path TemporaryNameFor(const std::filesystem::path& path, long pid) {
  return FolderOf(path) /
         ("." + path.filename().string() + std::string(kTemporaryTag) + std::to_string(pid));
}

void WriteFileAtomic(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path folder = FolderOf(path);
  const std::filesystem::path temporary = TemporaryNameFor(path, static_cast<long>(::getpid()));
  ::unlink(temporary.c_str());  // ours from an earlier call that failed half-way
  FileDescriptor fd(OpenUnnamed(folder));
  const bool unnamed = fd.get() >= 0;
  if (!unnamed) {
    if (errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL) {
      throw InputError(path.string(), "cannot be written: " + ErrnoText(errno));
    }
    fd.Reset(::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644));
    if (fd.get() < 0) throw InputError(path.string(), "cannot be written: " + ErrnoText(errno));
  }
  try {
    WriteAll(fd.get(), bytes, path);
    if (::fsync(fd.get()) != 0) {
      throw InputError(path.string(), "write failed: " + ErrnoText(errno));
    }
    if (unnamed) {
      // Give the unnamed file its temporary name (no privilege needed through /proc).
      const std::string self = "/proc/self/fd/" + std::to_string(fd.get());
      if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, temporary.c_str(), AT_SYMLINK_FOLLOW) != 0) {
        throw InputError(path.string(), "cannot be written: " + ErrnoText(errno));
      }
    }
    if (fd.Close() != 0) throw InputError(path.string(), "write failed: " + ErrnoText(errno));
    if (::rename(temporary.c_str(), path.c_str()) != 0) {
      throw InputError(path.string(), "cannot be written: " + ErrnoText(errno));
    }
  } catch (...) {
    ::unlink(temporary.c_str());
    throw;
  }
  SyncFolder(folder);
}

int RemoveStaleTemporaries(const std::filesystem::path& folder) {
  std::error_code ec;
  int removed = 0;
  for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::size_t tag = name.rfind(kTemporaryTag);
    if (name.empty() || name[0] != '.' || tag == std::string::npos) continue;
    const std::string digits = name.substr(tag + kTemporaryTag.size());
    if (digits.empty() || digits.size() > 9 ||
        digits.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    const long pid = std::stol(digits);
    // kill(pid, 0) fails with ESRCH once the process is gone (EPERM: it runs as another
    // user). Our own are being written by another thread, or were unlinked on failure.
    if (pid != static_cast<long>(::getpid()) && ::kill(static_cast<pid_t>(pid), 0) != 0 &&
        errno == ESRCH) {
      std::error_code remove_ec;
      if (std::filesystem::remove(it->path(), remove_ec)) ++removed;
    }
  }
  return removed;
}

}  // namespace mgso
