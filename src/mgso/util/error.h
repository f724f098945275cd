#pragma once
// Error types. Bad input (a missing or malformed file, a bad option value) raises
// InputError, whose message names where the problem is and what it is. Broken internal
// invariants (bugs) raise InternalError through MGSO_CHECK. Library code never exits or
// aborts; the command line turns these into a message and a non-zero exit status.
// Expected failures (tracking lost, an empty map) are values, not exceptions.

#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace mgso {

class InputError : public std::runtime_error {
 public:
  // "<source>: <problem>"; source is a file path, an option name, or a value. what() has
  // non-printable bytes escaped (EscapeNonPrintable); source() and problem() are as given.
  InputError(std::string source, std::string problem);
  // "<source>:<line>: <problem>" for problems at a line of a text file (line is 1-based).
  InputError(std::string source, int line, std::string problem);

  const std::string& source() const { return source_; }
  int line() const { return line_; }  // 0 when the problem has no line.
  const std::string& problem() const { return problem_; }

 private:
  std::string source_;
  int line_ = 0;
  std::string problem_;
};

class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// `text` with the bytes that would garble a terminal line written as escapes: control bytes
// other than line break and tab (\r, \x00, \x1b, ...) and bytes that are not valid UTF-8
// (\xff), so that an error quoting a binary file's content stays readable. Valid UTF-8
// (non-ASCII paths) is kept.
std::string EscapeNonPrintable(std::string_view text);

namespace internal {
[[noreturn]] void ThrowCheckFailure(const char* condition, const char* file, int line,
                                    const std::string& message);
}  // namespace internal

}  // namespace mgso

// Checks an internal invariant; on failure throws InternalError with the location.
// Usage: MGSO_CHECK(n > 0, "need at least one point, got " << n);
#define MGSO_CHECK(condition, message) /* NOLINT(bugprone-macro-parentheses) */ \
  do {                                                                          \
    if (!(condition)) {                                                         \
      std::ostringstream mgso_check_stream_;                                    \
      mgso_check_stream_ << message;                                            \
      ::mgso::internal::ThrowCheckFailure(#condition, __FILE__, __LINE__,       \
                                          mgso_check_stream_.str());            \
    }                                                                           \
  } while (false)
