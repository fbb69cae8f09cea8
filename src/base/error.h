// Errors that carry where they came from, so bad input prints `file:line: message`.
#pragma once

#include <stdexcept>
#include <string>

namespace sheer {

struct FileLoc {
  std::string file;
  int line = 0;  // 0: the file as a whole
  std::string ToString() const { return line > 0 ? file + ":" + std::to_string(line) : file; }
};

// A user-facing error: one line, no stack trace. main() prints it and exits non-zero.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  Error(const FileLoc& loc, const std::string& message) : std::runtime_error(loc.ToString() + ": " + message) {}
};

// Prints a one-line warning to stderr (`sheer: warning: ...`).
void Warning(const std::string& message);
void Warning(const FileLoc& loc, const std::string& message);

}  // namespace sheer
