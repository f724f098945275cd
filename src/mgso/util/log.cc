#include "mgso/util/log.h"

#include <string>

#include <spdlog/sinks/stdout_color_sinks.h>

#include "mgso/util/error.h"

namespace mgso {

void ConfigureLogging(std::string_view level) {
  const auto parsed = spdlog::level::from_str(std::string(level));
  if (parsed == spdlog::level::off && level != "off") {
    throw InputError("--log-level", "unknown level '" + std::string(level) +
                                        "' (trace, debug, info, warn, error, off)");
  }
  auto logger = spdlog::stderr_color_mt("mgso");
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  logger->set_level(parsed);
  spdlog::set_default_logger(logger);
}

}  // namespace mgso
