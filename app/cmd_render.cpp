// sheer render
#include "app/commands.h"
#include "base/error.h"

namespace sheer {

CommandRunner AddRenderCommand(CLI::App& app) {
  auto* command = app.add_subcommand("render", "render (not built yet)");
  auto options = std::make_shared<GlobalOptions>();
  AddGlobalOptions(command, options.get());
  return [options]() -> int {
    ApplyGlobalOptions(*options);
    throw Error("'sheer render' is not built yet");
  };
}

}  // namespace sheer
