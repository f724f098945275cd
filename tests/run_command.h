#pragma once
// Runs the mgso binary (or any command) for end-to-end tests and captures its output.

#include <string>
#include <vector>

namespace mgso::testing {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs `program args...` through /bin/sh with arguments quoted; waits for it to finish.
CommandResult RunCommand(const std::string& program, const std::vector<std::string>& args);

#ifdef MGSO_BINARY
inline CommandResult RunMgso(const std::vector<std::string>& args) {
  return RunCommand(MGSO_BINARY, args);
}
#endif

}  // namespace mgso::testing
