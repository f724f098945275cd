#include "mgso/synth/render_cache.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>
#include <thread>

#include <spdlog/spdlog.h>
#include <unistd.h>

#include "mgso/synth/render_cache_version.h"
#include "mgso/util/error.h"

namespace mgso::synth {
namespace {

std::string Hex(std::uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(value));
  return text;
}

}  // namespace

std::uint64_t HashBytes(std::string_view bytes, std::uint64_t hash) {
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

RenderCache::RenderCache(const std::filesystem::path& root) : dir_(root / kRenderCacheVersion) {
  std::error_code error;
  std::filesystem::create_directories(dir_, error);
  if (error) throw InputError(dir_.string(), "cannot create the render cache: " + error.message());
  for (const auto& entry : std::filesystem::directory_iterator(root, error)) {
    if (entry.path().filename() != kRenderCacheVersion && entry.is_directory()) {
      std::error_code ignored;  // another process may be removing it too
      std::filesystem::remove_all(entry.path(), ignored);
    }
  }
}

std::filesystem::path RenderCache::PathOf(std::string_view kind, std::uint64_t key) const {
  return dir_ / (std::string(kind) + "-" + Hex(key) + ".bin");
}

std::optional<std::string> RenderCache::Load(std::string_view kind, std::uint64_t key) const {
  std::error_code error;
  const std::filesystem::path path = PathOf(kind, key);
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (error) return std::nullopt;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (file == nullptr) return std::nullopt;
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (std::fread(bytes.data(), 1, bytes.size(), file.get()) != bytes.size()) return std::nullopt;
  return bytes;
}

void RenderCache::Store(std::string_view kind, std::uint64_t key, const std::string& bytes) const {
  const std::filesystem::path path = PathOf(kind, key);
  std::ostringstream suffix;
  suffix << ".tmp-" << ::getpid() << "-" << std::this_thread::get_id();
  std::filesystem::path temporary = path;
  temporary += suffix.str();
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      spdlog::warn("render cache: could not write {} (continuing without it)", path.string());
      return;
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) std::filesystem::remove(temporary, error);
}

std::shared_ptr<const RenderCache> RenderCacheFromEnvironment() {
  const char* root = std::getenv("MGSO_RENDER_CACHE");
  if (root == nullptr || *root == '\0') return nullptr;
  return std::make_shared<const RenderCache>(root);
}

}  // namespace mgso::synth
