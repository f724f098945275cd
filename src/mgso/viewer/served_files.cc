#include "mgso/viewer/served_files.h"

#include <algorithm>
#include <array>
#include <system_error>
#include <utility>

namespace mgso::viewer {
namespace fs = std::filesystem;
namespace {

bool AcceptableComponent(std::string_view part) {
  return !part.empty() && part.front() != '.';  // also ".", ".."
}

bool Inside(const fs::path& real, const fs::path& real_root) {
  auto r = real_root.begin();
  auto p = real.begin();
  for (; r != real_root.end(); ++r, ++p) {
    if (p == real.end() || *p != *r) return false;
  }
  return true;
}

}  // namespace

std::optional<fs::path> ResolveServedFile(const fs::path& root, std::string_view name) {
  if (name.empty() || name.front() == '/' || name.find('\\') != std::string_view::npos ||
      name.find('\0') != std::string_view::npos || name.size() > 4096) {
    return std::nullopt;
  }
  fs::path relative;
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t end = std::min(name.find('/', start), name.size());
    const std::string_view part = name.substr(start, end - start);
    if (!AcceptableComponent(part)) return std::nullopt;
    relative /= std::string(part);
    start = end + 1;
  }
  std::error_code ec;
  const fs::path real_root = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  const fs::path real = fs::canonical(root / relative, ec);
  if (ec || !Inside(real, real_root)) return std::nullopt;
  if (!fs::is_regular_file(real, ec) || ec) return std::nullopt;
  return real;
}

std::vector<std::string> ListServedFiles(const fs::path& root, std::size_t max_files) {
  std::vector<std::string> names;
  std::error_code ec;
  fs::recursive_directory_iterator it(root, fs::directory_options::none, ec);
  for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!name.empty() && name.front() == '.') {
      if (it->is_directory(ec)) it.disable_recursion_pending();
      continue;
    }
    // Lexically: the name as served, links not resolved.
    const std::string relative = it->path().lexically_relative(root).generic_string();
    if (!ResolveServedFile(root, relative)) continue;
    names.push_back(relative);
    if (names.size() >= max_files) break;
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string ContentTypeFor(std::string_view name) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 14> kTypes = {{
      {".html", "text/html; charset=utf-8"},
      // Not "text/javascript" or a bare "application/json": cpp-httplib compresses those
      // types (and text/*) with brotli at its highest quality on every request, which took
      // 4 s for the 3 MB bundle (11 s at the idle class during a live run). The viewer
      // serves localhost or an ssh tunnel: sent as they are.
      {".js", "application/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json; charset=utf-8"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".svg", "image/svg+xml"},
      {".txt", "text/plain; charset=utf-8"},
      {".yaml", "text/plain; charset=utf-8"},
      {".csv", "text/plain; charset=utf-8"},
      {".wasm", "application/wasm"},
      {".map", "application/json; charset=utf-8"},
      {".ply", "application/octet-stream"},
  }};
  for (const auto& [extension, type] : kTypes) {
    if (name.size() >= extension.size() &&
        name.substr(name.size() - extension.size()) == extension) {
      return std::string(type);
    }
  }
  return "application/octet-stream";
}

}  // namespace mgso::viewer
