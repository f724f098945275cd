#pragma once
// Subcommands of the `mgso` binary. Each Register* adds its CLI11 subcommand and returns
// the function that runs it after parsing (returning the process exit status).

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include <CLI/App.hpp>

namespace mgso::app {

using CommandRunner = std::function<int()>;

struct Command {
  CLI::App* subcommand = nullptr;  // owned by the parent CLI::App
  CommandRunner run;
};

// Exit statuses shared by every command.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // bad input or a failed run (message printed)
inline constexpr int kExitUsage = 2;    // unknown subcommand or bad option

// Camera parameters as printed by `calib` and `info`: "p0 p1 ...", 6 significant digits.
inline std::string JoinParams(const std::vector<double>& params) {
  std::string out;
  char buffer[32];
  for (double v : params) {
    std::snprintf(buffer, sizeof(buffer), "%s%.6g", out.empty() ? "" : " ", v);
    out += buffer;
  }
  return out;
}

Command RegisterCalibCommand(CLI::App& app);
Command RegisterInfoCommand(CLI::App& app);
Command RegisterSynthCommand(CLI::App& app);
Command RegisterOdometryCommand(CLI::App& app);
Command RegisterTrainCommand(CLI::App& app);
Command RegisterEvalCommand(CLI::App& app);
Command RegisterRunCommand(CLI::App& app);
Command RegisterViewCommand(CLI::App& app);

}  // namespace mgso::app
