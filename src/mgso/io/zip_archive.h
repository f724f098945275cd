#pragma once
// Read-only access to the members of a zip file (DSO's images.zip), through libzip when MGSO
// is built with it (MGSO_HAVE_LIBZIP); without it, opening an archive is an InputError that
// says so.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace mgso::io {

class ZipArchive {
 public:
  // Throws InputError(path, ...) if the file cannot be opened as a zip archive, or if MGSO was
  // built without libzip.
  explicit ZipArchive(const std::filesystem::path& path);
  ~ZipArchive();
  ZipArchive(const ZipArchive&) = delete;
  ZipArchive& operator=(const ZipArchive&) = delete;

  // True when this build can read zip files.
  static bool Supported();

  const std::filesystem::path& path() const { return path_; }
  // Member names (files only, not folders), in archive order.
  const std::vector<std::string>& names() const { return names_; }
  // The uncompressed bytes of a member; InputError naming "archive:member" if it cannot be
  // read (missing, corrupt, truncated).
  std::vector<std::uint8_t> Read(const std::string& name) const;

 private:
  struct Handle;
  std::filesystem::path path_;
  std::vector<std::string> names_;
  std::unique_ptr<Handle> handle_;
  mutable std::mutex mutex_;  // guards handle_: libzip archives are not thread-safe
};

}  // namespace mgso::io
