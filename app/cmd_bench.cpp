// sheer bench
#include "app/commands.h"
#include "base/error.h"

namespace sheer {

CommandRunner AddBenchCommand(CLI::App& app) {
  auto* command = app.add_subcommand("bench", "bench (not built yet)");
  auto options = std::make_shared<GlobalOptions>();
  AddGlobalOptions(command, options.get());
  return [options]() -> int {
    ApplyGlobalOptions(*options);
    throw Error("'sheer bench' is not built yet");
  };
}

}  // namespace sheer
