// sheer view
#include "app/commands.h"
#include "base/error.h"

namespace sheer {

CommandRunner AddViewCommand(CLI::App& app) {
  auto* command = app.add_subcommand("view", "view (not built yet)");
  auto options = std::make_shared<GlobalOptions>();
  AddGlobalOptions(command, options.get());
  return [options]() -> int {
    ApplyGlobalOptions(*options);
    throw Error("'sheer view' is not built yet");
  };
}

}  // namespace sheer
