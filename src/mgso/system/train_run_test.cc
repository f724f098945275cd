#include "mgso/system/train_run.h"

#include <string>

#include <gtest/gtest.h>

#include "mgso/util/error.h"

namespace mgso::system {
namespace {

constexpr std::uintmax_t kGiB = std::uintmax_t{1} << 30;

TEST(RequireFramesFitInMemory, RefusesWhatNeedsMoreThanHalfThePhysicalMemory) {
  // 640x480 at 15 bytes a pixel: 4.6 MB a frame. 2,000 frames (9.2 GB) fit half of 24 GiB;
  // 3,000 (13.8 GB) do not.
  EXPECT_NO_THROW(RequireFramesFitInMemory(2000, 640, 480, 24 * kGiB, "seq"));
  try {
    RequireFramesFitInMemory(3000, 640, 480, 24 * kGiB, "seq");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("seq: 3000 frames of 640x480 need about 13.8 GB", 0), 0u) << what;
    EXPECT_NE(what.find("--scale"), std::string::npos) << what;
  }
  // Far beyond any machine, and an unknown memory size (no check).
  EXPECT_THROW(RequireFramesFitInMemory(100'000'000, 640, 480, 24 * kGiB, "seq"), InputError);
  EXPECT_NO_THROW(RequireFramesFitInMemory(100'000'000, 640, 480, 0, "seq"));
  EXPECT_NO_THROW(RequireFramesFitInMemory(0, 640, 480, 1, "seq"));
}

}  // namespace
}  // namespace mgso::system
