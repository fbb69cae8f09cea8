// Where the subcommands find the default scene.
#pragma once

#include <string>

namespace sheer {

// scenes/default.json beside the executable's folder, else in the source tree; throws sheer::Error
// naming where it looked when neither exists.
std::string DefaultScenePath();

}  // namespace sheer
