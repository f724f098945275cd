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
#include <vector>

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

template <OptionsGroup Options>
std::string OptionsToYaml(const Options& options) {
  return FlatOptionsToYaml(FlattenOptions(options));
}

// Reads a whole text file; InputError naming the file if it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);
// Writes through a temporary file and a rename, so an existing file is never left half
// written.
void WriteTextFileAtomic(const std::filesystem::path& path, const std::string& text);

template <OptionsGroup Options>
void LoadOptionsYaml(const std::filesystem::path& path, Options& options) {
  ApplyOptionsYamlText(ReadTextFile(path), path.string(), options);
}

}  // namespace mgso::io
