// Runs every fuzz target over its committed seed corpus (fuzz/corpus/<target>/) and over
// the inputs that once crashed it (fuzz/regressions/<target>/), so that what the fuzzer
// found stays fixed in the normal build. docs/reliability.md, "Fuzzing".

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fuzz/fuzz_targets.h"

namespace mgso::fuzz {
namespace {

std::vector<std::filesystem::path> InputsOf(const std::string& target) {
  std::vector<std::filesystem::path> inputs;
  for (const char* kind : {"corpus", "regressions"}) {
    const std::filesystem::path folder = std::filesystem::path(MGSO_FUZZ_DIR) / kind / target;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
      if (entry.is_regular_file()) inputs.push_back(entry.path());
    }
  }
  std::sort(inputs.begin(), inputs.end());
  return inputs;
}

std::vector<std::uint8_t> ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// One test for all targets: ctest starts a process per test, which would cost more than the
// inputs themselves (all of them run in about 0.2 s).
TEST(FuzzRegression, EveryTargetHandlesItsCorpusAndRegressions) {
  for (const FuzzTarget& target : AllFuzzTargets()) {
    SCOPED_TRACE(std::string(target.name));
    const std::vector<std::filesystem::path> inputs = InputsOf(std::string(target.name));
    EXPECT_FALSE(inputs.empty()) << "no seed inputs under fuzz/corpus/" << target.name;
    for (const std::filesystem::path& input : inputs) {
      SCOPED_TRACE(input.string());
      const std::vector<std::uint8_t> bytes = ReadBytes(input);
      EXPECT_NO_THROW(target.run(bytes.data(), bytes.size()));
    }
  }
}

}  // namespace
}  // namespace mgso::fuzz
