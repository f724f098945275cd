// mgso: monocular dense SLAM (DSO-style photometric odometry + 3D Gaussian Splatting).
// Usage: mgso <command> [options]; `mgso --help` lists the commands.

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mgso/util/error.h"
#include "mgso/util/log.h"

#include "apps/mgso/commands.h"

namespace {

int RunMain(int argc, char** argv) {
  using namespace mgso::app;
  CLI::App app{
      "MGSO: monocular real-time dense SLAM. A direct photometric odometry (DSO) tracks one RGB "
      "camera; its dense point clouds seed a 3D Gaussian Splatting map."};
  app.require_subcommand(1);
  app.fallthrough();
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();

  const std::vector<Command> commands = {
      RegisterRunCommand(app),   RegisterCalibCommand(app),    RegisterInfoCommand(app),
      RegisterSynthCommand(app), RegisterOdometryCommand(app), RegisterTrainCommand(app),
      RegisterEvalCommand(app),  RegisterViewCommand(app),
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message (and usage) to stderr
    return kExitUsage;
  }

  try {
    mgso::ConfigureLogging(log_level);
    for (const Command& command : commands) {
      if (command.subcommand->parsed()) return command.run();
    }
    return kExitUsage;
  } catch (const mgso::InputError& e) {
    std::fprintf(stderr, "mgso: error: %s\n", e.what());
    return kExitFailure;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that the library did not check itself (a name over 255 bytes, a
    // file where a folder is needed): the user's mistake, reported with the path and reason.
    const std::string path = e.path1().empty() ? "a path" : e.path1().string();
    std::fprintf(stderr, "mgso: error: %s\n",
                 mgso::EscapeNonPrintable(path + ": " + e.code().message()).c_str());
    return kExitFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mgso: internal error: %s\n", e.what());
    return kExitFailure;
  }
}

}  // namespace

int main(int argc, char** argv) { return RunMain(argc, argv); }
