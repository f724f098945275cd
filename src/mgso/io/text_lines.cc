#include "mgso/io/text_lines.h"

#include <cctype>
#include <charconv>
#include <cmath>

#include "mgso/util/error.h"

namespace mgso::io {

std::vector<TextLine> SplitDataLines(const std::string& text) {
  std::vector<TextLine> lines;
  std::size_t start = 0;
  int number = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++number;
    std::string_view line(text.data() + start, end - start);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) {
      line.remove_suffix(1);
    }
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.front()))) {
      line.remove_prefix(1);
    }
    if (!line.empty() && line.front() != '#') lines.push_back({number, std::string(line)});
    if (end == text.size()) break;
    start = end + 1;
  }
  return lines;
}

std::vector<std::string> SplitTokens(std::string_view text, bool comma_separated) {
  std::vector<std::string> tokens;
  std::string current;
  auto flush = [&] {
    if (!current.empty()) tokens.push_back(current);
    current.clear();
  };
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c)) || (comma_separated && c == ',')) {
      flush();
    } else {
      current += c;
    }
  }
  flush();
  return tokens;
}

double ParseNumber(std::string_view token, const std::string& source, int line_number) {
  double value = 0;
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  if (begin != end && *begin == '+') ++begin;
  const auto result = std::from_chars(begin, end, value);
  if (begin == end || result.ec != std::errc() || result.ptr != end || !std::isfinite(value)) {
    // A binary file's "token" can be megabytes long: quote its start only.
    constexpr std::size_t kMaxQuoted = 40;
    const std::string quoted = token.size() <= kMaxQuoted
                                   ? std::string(token)
                                   : std::string(token.substr(0, kMaxQuoted)) + "...";
    throw InputError(source, line_number, "'" + quoted + "' is not a number");
  }
  return value;
}

std::vector<double> ParseNumbers(const TextLine& line, const std::string& source,
                                 bool comma_separated) {
  std::vector<double> values;
  for (const std::string& token : SplitTokens(line.text, comma_separated)) {
    values.push_back(ParseNumber(token, source, line.number));
  }
  return values;
}

}  // namespace mgso::io
