#include "test_support.h"

#include <sys/wait.h>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace sheer::test {

std::string ModelsDir() {
  const char* env = std::getenv("SHEER_MODELS");
  return env && *env ? env : SHEER_MODELS_DIR;
}

std::string ModelPath(const std::string& relative) {
  std::filesystem::path p = std::filesystem::path(ModelsDir()) / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

std::string TempDir() {
  // Removes this process's folders when it exits.
  struct Folders {
    std::vector<std::string> paths;
    ~Folders() {
      std::error_code ignored;
      for (const std::string& path : paths) std::filesystem::remove_all(path, ignored);
    }
  };
  static Folders folders;
  // mkdtemp gives a new empty folder every call: a name built from the process id can meet a folder
  // left by an earlier run whose process had the same id, with its files still in it.
  std::string pattern = (std::filesystem::temp_directory_path() / "sheer-test-XXXXXX").string();
  if (!::mkdtemp(pattern.data())) throw std::runtime_error("cannot create a folder like " + pattern);
  folders.paths.push_back(pattern);
  return pattern;
}

std::string WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string GarbageBytes(int bytes) {
  std::string garbage;
  uint32_t x = 12345;
  for (int i = 0; i < bytes; ++i) {
    x = x * 1664525u + 1013904223u;
    garbage += char(x >> 24);
  }
  return garbage;
}

std::string SheerBinary() { return SHEER_BINARY; }

CommandResult RunSheer(const std::string& arguments) {
  return RunCommand(std::string("'") + SHEER_BINARY + "' " + arguments);
}

CommandResult RunCommand(const std::string& command_line) {
  CommandResult result;
  std::string command = command_line + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

}  // namespace sheer::test
