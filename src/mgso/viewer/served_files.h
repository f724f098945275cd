#pragma once
// Which files the viewer serves: a request names a file under one root folder (the run
// folder, or the built front end), and only a regular file inside that folder is answered.
// Refused: empty, absolute or backslashed names, "." and ".." components, empty components
// ("a//b"), hidden names (".mgso.lock", the atomic writer's temporaries), NUL bytes, and any
// name whose real path (symlinks resolved) leaves the root.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mgso::viewer {

// The file `name` (a decoded URL path below the root, "report/a.png") names under `root`,
// or nullopt when it is refused or is not a regular file.
std::optional<std::filesystem::path> ResolveServedFile(const std::filesystem::path& root,
                                                       std::string_view name);

// The regular files under `root` that ResolveServedFile would serve, as relative names
// with '/' separators, sorted (at most max_files).
std::vector<std::string> ListServedFiles(const std::filesystem::path& root,
                                         std::size_t max_files = 10000);

// The Content-Type for a file name's extension ("application/octet-stream" by default).
std::string ContentTypeFor(std::string_view name);

}  // namespace mgso::viewer
