// The libFuzzer entry point of one target (MGSO_FUZZ_TARGET, set per executable by
// fuzz/CMakeLists.txt); only the fuzz build (MGSO_FUZZ=ON, scripts/fuzz.sh) compiles it.

#include <cstddef>
#include <cstdint>

#include "fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return mgso::fuzz::MGSO_FUZZ_TARGET(data, size);
}
