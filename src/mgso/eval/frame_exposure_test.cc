#include "mgso/eval/frame_exposure.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/testing/temp_dir.h"
#include "mgso/util/error.h"

namespace mgso::eval {
namespace {

TEST(Exposures, RoundTripAndMalformedLinesNameTheFile) {
  testing::ScopedTempDir dir;
  const std::vector<FrameExposure> exposures = {{1.0, {1.0f, 0.0f}},
                                                {1.0333333333333332, {0.7312f, -0.0125f}}};
  const std::filesystem::path path = dir.WriteFile("exposure.txt", FormatExposures(exposures));
  const std::vector<FrameExposure> read = ReadExposures(path);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[1].timestamp, exposures[1].timestamp);
  EXPECT_EQ(read[1].exposure.gain, exposures[1].exposure.gain);
  EXPECT_EQ(read[1].exposure.offset, exposures[1].exposure.offset);
  for (const char* bad : {"1 0.5\n", "1 0 0.1\n", "1 -2 0\n", "1 nan 0\n", "1 1 0 4\n",
                          "2 1 0\n1 1 0\n", "x 1 0\n"}) {
    const std::filesystem::path file = dir.WriteFile("bad.txt", bad);
    try {
      ReadExposures(file);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.txt"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ReadExposures(dir.path() / "missing.txt"), InputError);
}

}  // namespace
}  // namespace mgso::eval
