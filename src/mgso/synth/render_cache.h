#pragma once
// A folder, shared by processes, that keeps the expensive products of synthetic data: each
// scene's bake (generated textures, baked lightmaps, seconds per scene) and rendered
// radiance frames (about 0.7 CPU-seconds each at 640×480). The test suite builds each scene
// and renders each view once instead of once per test process (MGSO_RENDER_CACHE).
//
// - Keys hash everything an entry depends on, and entries live under a folder named by a
//   hash of the synth, geometry and image sources (render_cache_version.h, generated at build
//   time): a changed renderer never reads an old entry, and the folders of other versions
//   are removed when the cache is opened.
// - An entry is written to a temporary file and renamed into place, so a reader in another
//   process never sees half a file; a damaged entry fails its checks and is rebuilt.
// - Results are bit-identical with and without a cache (synth_cache_test.cc).
// Writes are best effort: a full disk costs time, never a result.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace mgso::synth {

class RenderCache {
 public:
  // Opens (creates) root/<version>/ and removes other versions' folders under root.
  // Throws InputError when root cannot be created.
  explicit RenderCache(const std::filesystem::path& root);

  const std::filesystem::path& dir() const { return dir_; }

  // The entry's bytes, or nothing when absent or unreadable.
  std::optional<std::string> Load(std::string_view kind, std::uint64_t key) const;
  void Store(std::string_view kind, std::uint64_t key, const std::string& bytes) const;

 private:
  std::filesystem::path PathOf(std::string_view kind, std::uint64_t key) const;
  std::filesystem::path dir_;
};

// The cache in the folder named by the environment variable MGSO_RENDER_CACHE, or null when
// it is unset or empty.
std::shared_ptr<const RenderCache> RenderCacheFromEnvironment();

// 64-bit FNV-1a of `bytes`, continued from `hash`.
std::uint64_t HashBytes(std::string_view bytes, std::uint64_t hash = 0xcbf29ce484222325ULL);

}  // namespace mgso::synth
