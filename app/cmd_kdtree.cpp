// sheer kdtree
#include "app/commands.h"
#include "base/error.h"

namespace sheer {

CommandRunner AddKdtreeCommand(CLI::App& app) {
  auto* command = app.add_subcommand("kdtree", "kdtree (not built yet)");
  auto options = std::make_shared<GlobalOptions>();
  AddGlobalOptions(command, options.get());
  return [options]() -> int {
    ApplyGlobalOptions(*options);
    throw Error("'sheer kdtree' is not built yet");
  };
}

}  // namespace sheer
