#include "mgso/util/error.h"

#include <utility>

namespace mgso {

InputError::InputError(std::string source, std::string problem)
    : std::runtime_error(source + ": " + problem),
      source_(std::move(source)),
      problem_(std::move(problem)) {}

InputError::InputError(std::string source, int line, std::string problem)
    : std::runtime_error(source + ":" + std::to_string(line) + ": " + problem),
      source_(std::move(source)),
      line_(line),
      problem_(std::move(problem)) {}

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
