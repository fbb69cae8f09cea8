#include "base/error.h"

#include <cstdio>

namespace sheer {

void Warning(const std::string& message) { std::fprintf(stderr, "sheer: warning: %s\n", message.c_str()); }

void Warning(const FileLoc& loc, const std::string& message) { Warning(loc.ToString() + ": " + message); }

}  // namespace sheer
