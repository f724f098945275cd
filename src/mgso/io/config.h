#pragma once
// YAML configuration for Options structs (see mgso/util/options.h): load a config file into
// options, and write the effective options next to every output.
//
// Files are nested maps mirroring the option groups:
//   tracker:
//     max_iterations: 50
// A key that no option has is an error naming the file and the key, so that a typo never
// silently falls back to a default.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mgso/util/file_read.h"
#include "mgso/util/options.h"

namespace mgso::io {

// The YAML text's leaves as (dotted key, scalar text) pairs; sequences become "[a, b]".
// Throws InputError(source, line, problem) on malformed YAML.
std::vector<std::pair<std::string, std::string>> ReadYamlLeaves(const std::string& text,
                                                                const std::string& source);
// Renders flattened options as nested YAML.
std::string FlatOptionsToYaml(const std::vector<std::pair<std::string, std::string>>& flat);

template <OptionsGroup Options>
void LoadOptionsYaml(const std::filesystem::path& path, Options& options);

template <OptionsGroup Options>
void ApplyOptionsYamlText(const std::string& text, const std::string& source, Options& options) {
  for (const auto& [key, value] : ReadYamlLeaves(text, source)) {
    SetOption(options, key, value, source);
  }
}

// The keys under `prefix` (e.g. "dataset.") of a written config (a run's config.yaml) into
// `options`, the prefix removed; keys that `options` does not have are ignored (a config of
// another version of the program).
template <OptionsGroup Options>
void ApplyOptionsYamlSubtree(const std::string& text, const std::string& source,
                             std::string_view prefix, Options& options) {
  for (const auto& [key, value] : ReadYamlLeaves(text, source)) {
    if (key.starts_with(prefix)) TrySetOption(options, key.substr(prefix.size()), value, source);
  }
}

template <OptionsGroup Options>
std::string OptionsToYaml(const Options& options) {
  return FlatOptionsToYaml(FlattenOptions(options));
}

// Reads a whole text file; InputError naming the file if it cannot be read, is not a regular
// file (a folder, /dev/zero) or is larger than max_bytes (mgso/util/file_read.h).
std::string ReadTextFile(const std::filesystem::path& path,
                         std::uintmax_t max_bytes = kMaxTextFileBytes);
// Whole or absent after any stop, even a SIGKILL or a power loss (WriteFileAtomic,
// mgso/util/atomic_file.h).
void WriteTextFileAtomic(const std::filesystem::path& path, const std::string& text);

template <OptionsGroup Options>
void LoadOptionsYaml(const std::filesystem::path& path, Options& options) {
  ApplyOptionsYamlText(ReadTextFile(path, kMaxSettingsFileBytes), path.string(), options);
}

}  // namespace mgso::io
