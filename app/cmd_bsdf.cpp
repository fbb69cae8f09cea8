// sheer bsdf
#include "app/commands.h"
#include "base/error.h"

namespace sheer {

CommandRunner AddBsdfCommand(CLI::App& app) {
  auto* command = app.add_subcommand("bsdf", "bsdf (not built yet)");
  auto options = std::make_shared<GlobalOptions>();
  AddGlobalOptions(command, options.get());
  return [options]() -> int {
    ApplyGlobalOptions(*options);
    throw Error("'sheer bsdf' is not built yet");
  };
}

}  // namespace sheer
