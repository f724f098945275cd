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

// A command started in the background (fork and exec, no shell), its stdout and stderr
// going to a log file, so that a test can signal it while it runs. The destructor kills
// and reaps it if it still runs.
class BackgroundCommand {
 public:
  BackgroundCommand(const std::string& program, const std::vector<std::string>& args,
                    const std::string& log_path);
  ~BackgroundCommand();
  BackgroundCommand(const BackgroundCommand&) = delete;
  BackgroundCommand& operator=(const BackgroundCommand&) = delete;

  void Signal(int signal) const;
  // Waits for it to end; the exit status as RunCommand's (128 + signal if killed).
  int Wait();
  // Whether it still runs (reaps it if it has ended).
  bool Running();
  std::string Output() const;  // the log so far

 private:
  int pid_ = -1;
  int status_ = -1;
  std::string log_path_;
};

#ifdef MGSO_BINARY
inline CommandResult RunMgso(const std::vector<std::string>& args) {
  return RunCommand(MGSO_BINARY, args);
}
#endif

}  // namespace mgso::testing
