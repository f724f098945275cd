#include "mgso/testing/temp_dir.h"

#include <atomic>
#include <fstream>
#include <random>
#include <stdexcept>
#include <system_error>

namespace mgso::testing {

ScopedTempDir::ScopedTempDir() {
  std::random_device rd;
  const auto base = std::filesystem::temp_directory_path();
  for (int attempt = 0; attempt < 100; ++attempt) {
    auto candidate = base / ("mgso_test_" + std::to_string(rd()) + "_" + std::to_string(attempt));
    std::error_code ec;
    if (std::filesystem::create_directory(candidate, ec)) {
      path_ = candidate;
      return;
    }
  }
  throw std::runtime_error("could not create a temporary directory in " + base.string());
}

ScopedTempDir::~ScopedTempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::filesystem::path ScopedTempDir::WriteFile(const std::string& relative,
                                               const std::string& contents) const {
  const auto full = path_ / relative;
  std::filesystem::create_directories(full.parent_path());
  std::ofstream out(full, std::ios::binary);
  out << contents;
  if (!out) throw std::runtime_error("could not write " + full.string());
  return full;
}

std::filesystem::path SharedDataDir() {
#ifdef MGSO_SHARED_DATA_DIR
  return std::filesystem::path(MGSO_SHARED_DATA_DIR);
#else
  return std::filesystem::path("../shared/data");
#endif
}

}  // namespace mgso::testing
