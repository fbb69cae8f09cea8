// libFuzzer target: an OBJ file and its MTL file. The input is the OBJ text, optionally followed by
// a line `@@MTL@@` and the text of fuzz.mtl. Any sheer::Error is a clean rejection; a crash,
// sanitizer report or hang is a bug.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "base/error.h"
#include "scene/load.h"

namespace {

const std::string& Dir() {
  static const std::string dir = [] {
    auto path = std::filesystem::temp_directory_path() / ("sheer-obj-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
    return path.string();
  }();
  return dir;
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string input(reinterpret_cast<const char*>(data), size);
  const std::string marker = "\n@@MTL@@\n";
  size_t split = input.find(marker);
  Write(Dir() + "/fuzz.obj", input.substr(0, split));
  Write(Dir() + "/fuzz.mtl", split == std::string::npos ? std::string() : input.substr(split + marker.size()));
  try {
    sheer::Scene scene = sheer::LoadObjScene(Dir() + "/fuzz.obj");
  } catch (const sheer::Error&) {
  }
  return 0;
}
