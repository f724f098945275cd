#pragma once
// What the fuzz targets share: a scratch folder for the parsers that only read paths, and
// the rule that InputError is the expected way to reject bad bytes.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "mgso/util/error.h"

namespace mgso::fuzz {

// A folder private to this process (removed at exit), emptied and re-created for each
// input: `name` is its leaf, so that parsers that read meaning from a folder's name (TUM's
// freiburg1/2/3) see the one asked for.
std::filesystem::path FreshScratchFolder(const std::string& name);

// Writes the bytes to `path` (creating its parent folders).
void WriteFile(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size);
void WriteFile(const std::filesystem::path& path, const std::string& text);

inline std::string AsString(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Runs `parse`; an InputError is bad input rejected as it should be. Every other exception
// escapes: libFuzzer reports it as a crash, the regression test as a failure.
template <typename Parse>
void ExpectOnlyInputErrors(Parse&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  }
}

}  // namespace mgso::fuzz
