#pragma once
// Logging goes through spdlog's default logger (stderr). This header only adds the
// set-up function used by the command line; modules call spdlog::info/warn/debug.

#include <string_view>

#include <spdlog/spdlog.h>

namespace mgso {

// Sets the level of the default logger from a name: trace, debug, info, warn, error, off.
// Throws InputError for an unknown name.
void ConfigureLogging(std::string_view level);

}  // namespace mgso
