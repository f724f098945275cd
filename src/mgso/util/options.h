#pragma once
// Reflection for Options structs, so that every component's settings can be read from a
// YAML config, overridden with `--set key=value`, and written next to every output
// without hand-written glue per field.
//
// An Options struct lists its fields (and nested option groups) in VisitFields:
//
//   struct TrackerOptions {
//     int max_iterations = 50;     // LM iterations at level 0 (DSO's default).
//     std::string mode = "free";
//     template <class V> void VisitFields(V&& v) {
//       v("max_iterations", max_iterations);
//       v("mode", mode);
//     }
//     void Validate() const;      // throws InputError naming the field
//   };
//
// Supported field types: bool, integers, float, double, std::string, std::vector of
// numbers, and nested structs that have VisitFields (they become dotted key prefixes,
// e.g. "tracker.max_iterations").

#include <charconv>
#include <concepts>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "mgso/util/error.h"

namespace mgso {

template <typename T>
concept OptionsGroup = requires(T& t) {
  t.VisitFields([](std::string_view, auto&) {});
};

namespace options_internal {

std::string FormatDouble(double value);
// Parsers throw InputError(source, "...") on a malformed value.
bool ParseBool(std::string_view text, std::string_view source);
long long ParseInteger(std::string_view text, std::string_view source);
unsigned long long ParseUnsigned(std::string_view text, std::string_view source);
double ParseDouble(std::string_view text, std::string_view source);
std::vector<std::string> SplitList(std::string_view text);  // "[1, 2, 3]" or "1,2,3"

template <typename T>
std::string FormatValue(const T& value) {
  if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::is_integral_v<T>) {
    return std::to_string(value);
  } else if constexpr (std::is_floating_point_v<T>) {
    return FormatDouble(static_cast<double>(value));
  } else if constexpr (std::is_same_v<T, std::string>) {
    return value;
  } else {
    std::string out = "[";
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (i > 0) out += ", ";
      out += FormatValue(value[i]);
    }
    return out + "]";
  }
}

template <typename T>
void ParseValue(std::string_view text, std::string_view source, T& out) {
  if constexpr (std::is_same_v<T, bool>) {
    out = ParseBool(text, source);
  } else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>) {
    const unsigned long long v = ParseUnsigned(text, source);
    if (v > static_cast<unsigned long long>(std::numeric_limits<T>::max())) {
      throw InputError(std::string(source), "value " + std::string(text) + " is out of range");
    }
    out = static_cast<T>(v);
  } else if constexpr (std::is_integral_v<T>) {
    const long long v = ParseInteger(text, source);
    if (v < static_cast<long long>(std::numeric_limits<T>::min()) ||
        v > static_cast<long long>(std::numeric_limits<T>::max())) {
      throw InputError(std::string(source), "value " + std::string(text) + " is out of range");
    }
    out = static_cast<T>(v);
  } else if constexpr (std::is_floating_point_v<T>) {
    out = static_cast<T>(ParseDouble(text, source));
  } else if constexpr (std::is_same_v<T, std::string>) {
    out = std::string(text);
  } else {
    using Element = typename T::value_type;
    T parsed;
    for (const std::string& item : SplitList(text)) {
      Element element{};
      ParseValue(item, source, element);
      parsed.push_back(element);
    }
    out = std::move(parsed);
  }
}

}  // namespace options_internal

// Every (dotted key, value as text) of an options struct, in declaration order.
template <OptionsGroup Options>
std::vector<std::pair<std::string, std::string>> FlattenOptions(const Options& options,
                                                                const std::string& prefix = "") {
  std::vector<std::pair<std::string, std::string>> out;
  auto& mutable_options = const_cast<Options&>(options);  // VisitFields only reads here.
  mutable_options.VisitFields([&](std::string_view name, auto& field) {
    using Field = std::remove_cvref_t<decltype(field)>;
    const std::string key = prefix.empty() ? std::string(name) : prefix + "." + std::string(name);
    if constexpr (OptionsGroup<Field>) {
      auto nested = FlattenOptions(field, key);
      out.insert(out.end(), nested.begin(), nested.end());
    } else {
      out.emplace_back(key, options_internal::FormatValue(field));
    }
  });
  return out;
}

// Sets the field at a dotted key from text. `source` names where the text came from (a
// config file, "--set"), for the error message. Returns false if no field has that key.
template <OptionsGroup Options>
bool TrySetOption(Options& options, std::string_view key, std::string_view value,
                  std::string_view source) {
  bool found = false;
  options.VisitFields([&](std::string_view name, auto& field) {
    if (found) return;
    using Field = std::remove_cvref_t<decltype(field)>;
    if constexpr (OptionsGroup<Field>) {
      if (key.size() > name.size() && key.substr(0, name.size()) == name &&
          key[name.size()] == '.') {
        found = TrySetOption(field, key.substr(name.size() + 1), value, source);
      }
    } else {
      if (key == name) {
        try {
          options_internal::ParseValue(value, source, field);
        } catch (const InputError& e) {
          throw InputError(std::string(source),
                           "option '" + std::string(key) + "': " + e.problem());
        }
        found = true;
      }
    }
  });
  return found;
}

// As TrySetOption, but an unknown key is an InputError naming the source and key.
template <OptionsGroup Options>
void SetOption(Options& options, std::string_view key, std::string_view value,
               std::string_view source) {
  if (!TrySetOption(options, key, value, source)) {
    throw InputError(std::string(source), "unknown option '" + std::string(key) + "'");
  }
}

// Applies "key=value" overrides (the command line's --set) in order.
template <OptionsGroup Options>
void ApplyOverrides(Options& options, const std::vector<std::string>& assignments) {
  for (const std::string& assignment : assignments) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError("--set " + assignment, "expected key=value");
    }
    SetOption(options, std::string_view(assignment).substr(0, eq),
              std::string_view(assignment).substr(eq + 1), "--set " + assignment);
  }
}

// Helper for Validate(): throws InputError("option <name>", "<problem>") unless ok. `name` is
// the path a user types (`odometry.window.max_iterations`, as in config.yaml and --set).
inline void Require(bool ok, std::string_view name, std::string_view problem) {
  if (!ok) throw InputError("option " + std::string(name), std::string(problem));
}
// The same for an options group that appears in more than one place: `at` is its path
// ("odometry.initializer.selector."), `field` the field's name.
inline void Require(bool ok, std::string_view at, std::string_view field,
                    std::string_view problem) {
  if (!ok) throw InputError("option " + std::string(at) + std::string(field), std::string(problem));
}

}  // namespace mgso
