#pragma once
// A temporary directory that is removed when the object goes out of scope.

#include <filesystem>
#include <string>

namespace mgso::testing {

class ScopedTempDir {
 public:
  ScopedTempDir();
  ~ScopedTempDir();
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // Writes `contents` to path()/relative (creating parent folders) and returns the full path.
  std::filesystem::path WriteFile(const std::string& relative, const std::string& contents) const;

 private:
  std::filesystem::path path_;
};

// Folder of real dataset files beside the project (../shared/data).
std::filesystem::path SharedDataDir();

}  // namespace mgso::testing
