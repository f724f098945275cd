#include "mgso/util/error.h"

#include <utility>

namespace mgso {

InputError::InputError(std::string source, std::string problem)
    : std::runtime_error(EscapeNonPrintable(source + ": " + problem)),
      source_(std::move(source)),
      problem_(std::move(problem)) {}

InputError::InputError(std::string source, int line, std::string problem)
    : std::runtime_error(EscapeNonPrintable(source + ":" + std::to_string(line) + ": " + problem)),
      source_(std::move(source)),
      line_(line),
      problem_(std::move(problem)) {}

namespace {

// Length of the valid UTF-8 sequence starting at text[i] (2 to 4 bytes), 0 if there is none.
std::size_t Utf8SequenceLength(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  const std::size_t length = lead >= 0xC2 && lead <= 0xDF   ? 2
                             : lead >= 0xE0 && lead <= 0xEF ? 3
                             : lead >= 0xF0 && lead <= 0xF4 ? 4
                                                            : 0;
  if (length == 0 || i + length > text.size()) return 0;
  for (std::size_t k = i + 1; k < i + length; ++k) {
    if ((byte(k) & 0xC0) != 0x80) return 0;
  }
  return length;
}

}  // namespace

std::string EscapeNonPrintable(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if ((c >= 0x20 && c < 0x7F) || c == '\n' || c == '\t') {
      out += static_cast<char>(c);
      ++i;
    } else if (const std::size_t length = c >= 0x80 ? Utf8SequenceLength(text, i) : 0) {
      out.append(text.substr(i, length));
      i += length;
    } else {
      if (c == '\r') {
        out += "\\r";
      } else {
        out += "\\x";
        out += kHex[c >> 4];
        out += kHex[c & 0xF];
      }
      ++i;
    }
  }
  return out;
}

namespace internal {

void ThrowCheckFailure(const char* condition, const char* file, int line,
                       const std::string& message) {
  std::string text = std::string("internal check failed at ") + file + ":" + std::to_string(line) +
                     ": (" + condition + ")";
  if (!message.empty()) text += " " + message;
  throw InternalError(text);
}

}  // namespace internal
}  // namespace mgso
