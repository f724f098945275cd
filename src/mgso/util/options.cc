#include "mgso/util/options.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

namespace mgso::options_internal {
namespace {

std::string_view Trim(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) {
    text.remove_prefix(1);
  }
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) {
    text.remove_suffix(1);
  }
  return text;
}

std::string Lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

}  // namespace

std::string FormatDouble(double value) {
  if (std::isnan(value)) return ".nan";
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  std::array<char, 64> buffer{};
  // Shortest text that reads back to the same double.
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  std::string text(buffer.data(), result.ptr);
  // Keep floats recognisable as such in YAML ("1" -> "1.0").
  if (text.find_first_of(".eE") == std::string::npos) text += ".0";
  return text;
}

bool ParseBool(std::string_view text, std::string_view source) {
  const std::string v = Lower(Trim(text));
  if (v == "true" || v == "1" || v == "yes" || v == "on") return true;
  if (v == "false" || v == "0" || v == "no" || v == "off") return false;
  throw InputError(std::string(source), "'" + std::string(text) + "' is not a boolean");
}

long long ParseInteger(std::string_view text, std::string_view source) {
  const std::string_view t = Trim(text);
  long long value = 0;
  const auto result = std::from_chars(t.data(), t.data() + t.size(), value);
  if (t.empty() || result.ec != std::errc() || result.ptr != t.data() + t.size()) {
    throw InputError(std::string(source), "'" + std::string(text) + "' is not an integer");
  }
  return value;
}

unsigned long long ParseUnsigned(std::string_view text, std::string_view source) {
  const std::string_view t = Trim(text);
  unsigned long long value = 0;
  const auto result = std::from_chars(t.data(), t.data() + t.size(), value);
  if (t.empty() || result.ec != std::errc() || result.ptr != t.data() + t.size()) {
    throw InputError(std::string(source),
                     "'" + std::string(text) + "' is not a non-negative integer");
  }
  return value;
}

double ParseDouble(std::string_view text, std::string_view source) {
  const std::string v = Lower(Trim(text));
  if (v == ".nan" || v == "nan") return NAN;
  if (v == ".inf" || v == "inf" || v == "+.inf") return INFINITY;
  if (v == "-.inf" || v == "-inf") return -INFINITY;
  double value = 0;
  const char* begin = v.data();
  const char* end = v.data() + v.size();
  if (!v.empty() && *begin == '+') ++begin;
  const auto result = std::from_chars(begin, end, value);
  if (begin == end || result.ec != std::errc() || result.ptr != end) {
    throw InputError(std::string(source), "'" + std::string(text) + "' is not a number");
  }
  return value;
}

std::vector<std::string> SplitList(std::string_view text) {
  std::string_view t = Trim(text);
  if (!t.empty() && t.front() == '[') t.remove_prefix(1);
  if (!t.empty() && t.back() == ']') t.remove_suffix(1);
  std::vector<std::string> items;
  while (!Trim(t).empty()) {
    const auto comma = t.find(',');
    items.emplace_back(Trim(t.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    t.remove_prefix(comma + 1);
  }
  return items;
}

}  // namespace mgso::options_internal
