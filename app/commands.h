// The sheer subcommands. Each registers itself on the command line in its own app/cmd_*.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace sheer {

// Options every subcommand takes.
struct GlobalOptions {
  std::string backend = "cpu";
  int threads = 0;
};

// Adds the global options to a subcommand.
void AddGlobalOptions(CLI::App* command, GlobalOptions* options);
// Applies them (threads, backend choice) before a subcommand runs.
void ApplyGlobalOptions(const GlobalOptions& options);

// A registered command runs through `run` after parsing; it returns the process exit code.
using CommandRunner = std::function<int()>;

CommandRunner AddRenderCommand(CLI::App& app);
CommandRunner AddViewCommand(CLI::App& app);
CommandRunner AddBenchCommand(CLI::App& app);
CommandRunner AddKdtreeCommand(CLI::App& app);
CommandRunner AddBsdfCommand(CLI::App& app);

}  // namespace sheer
