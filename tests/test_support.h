// Helpers shared by the tests: where the third-party models are, temporary files, running build/sheer.
#pragma once

#include <string>

namespace sheer::test {

// The third-party models folder: $SHEER_MODELS, else the build's SHEER_MODELS_DIR setting.
std::string ModelsDir();
// Path of a model under the models folder, or "" where the folder or file is absent.
std::string ModelPath(const std::string& relative);
// A new empty temporary folder, removed when the test process exits.
std::string TempDir();
// Writes text to a file, returning its path.
std::string WriteFile(const std::string& path, const std::string& text);
// `bytes` pseudo-random bytes (a fixed linear congruential sequence): binary garbage for loaders.
std::string GarbageBytes(int bytes);

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
// Runs build/sheer with the given arguments (a shell string) and captures its output.
CommandResult RunSheer(const std::string& arguments);
// Runs a shell command line and captures its output.
CommandResult RunCommand(const std::string& command_line);
// The path of build/sheer.
std::string SheerBinary();

}  // namespace sheer::test

// Skips the test with a clear message when a third-party model is absent.
#define SHEER_REQUIRE_MODEL(var, relative)                                                    \
  std::string var = ::sheer::test::ModelPath(relative);                                       \
  if (var.empty())                                                                            \
  GTEST_SKIP() << "model " << (relative) << " not found under " << ::sheer::test::ModelsDir() \
               << " (set SHEER_MODELS to its folder)"
