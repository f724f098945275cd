// Runs every fuzz target over its committed seed corpus (fuzz/corpus/<target>/) and over
// the inputs that once crashed it (fuzz/regressions/<target>/), so that what the fuzzer
// found stays fixed in the normal build. docs/reliability.md, "Fuzzing".

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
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

class FuzzRegression : public testing::TestWithParam<FuzzTarget> {};

}  // namespace

// The target's name in gtest's messages (instead of its bytes).
void PrintTo(const FuzzTarget& target, std::ostream* out) { *out << target.name; }

namespace {

TEST_P(FuzzRegression, EveryCorpusAndRegressionInputIsHandled) {
  const FuzzTarget& target = GetParam();
  const std::vector<std::filesystem::path> inputs = InputsOf(std::string(target.name));
  EXPECT_FALSE(inputs.empty()) << "no seed inputs under fuzz/corpus/" << target.name;
  for (const std::filesystem::path& input : inputs) {
    SCOPED_TRACE(input.string());
    const std::vector<std::uint8_t> bytes = ReadBytes(input);
    EXPECT_NO_THROW(target.run(bytes.data(), bytes.size()));
  }
}

INSTANTIATE_TEST_SUITE_P(AllTargets, FuzzRegression, testing::ValuesIn(AllFuzzTargets()),
                         [](const testing::TestParamInfo<FuzzTarget>& target_info) {
                           return std::string(target_info.param.name);
                         });

}  // namespace
}  // namespace mgso::fuzz
