#include "mgso/util/error.h"

#include <gtest/gtest.h>

namespace mgso {
namespace {

TEST(InputError, MessageNamesSourceLineAndProblem) {
  const InputError with_line("calib/camera.txt", 3, "expected 2 numbers, got 1");
  EXPECT_STREQ(with_line.what(), "calib/camera.txt:3: expected 2 numbers, got 1");
  EXPECT_EQ(with_line.line(), 3);
  EXPECT_EQ(with_line.source(), "calib/camera.txt");
  const InputError no_line("images/000.png", "cannot be read");
  EXPECT_STREQ(no_line.what(), "images/000.png: cannot be read");
  EXPECT_EQ(no_line.line(), 0);
}

TEST(InputError, EscapesNonPrintableBytesOfQuotedContent) {
  using namespace std::string_literals;  // the \0 stays in the string
  const InputError error("t.txt", 2, "'a\0b\x1b\xff\r' is not a number"s);
  EXPECT_STREQ(error.what(), "t.txt:2: 'a\\x00b\\x1b\\xff\\r' is not a number");
  EXPECT_EQ(EscapeNonPrintable("caf\xc3\xa9/x\ty\nz"), "caf\xc3\xa9/x\ty\nz");
}

TEST(Check, ThrowsInternalErrorWithLocation) {
  try {
    const int n = 0;
    MGSO_CHECK(n > 0, "n was " << n);
    FAIL() << "no throw";
  } catch (const InternalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("n > 0"), std::string::npos);
    EXPECT_NE(what.find("n was 0"), std::string::npos);
    EXPECT_NE(what.find("error_test.cc"), std::string::npos);
  }
  EXPECT_NO_THROW(MGSO_CHECK(true, ""));
}

}  // namespace
}  // namespace mgso
