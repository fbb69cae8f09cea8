// libFuzzer target: a JSON scene file beside a small valid room (room.obj, room.mtl). Any
// sheer::Error is a clean rejection; a crash, sanitizer report or hang is a bug.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "base/error.h"
#include "scene/load.h"

namespace {

void Write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

const std::string& Dir() {
  static const std::string dir = [] {
    auto path = std::filesystem::temp_directory_path() / ("sheer-scene-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
    Write((path / "room.obj").string(),
          "mtllib room.mtl\nv -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\nusemtl floor\nf 1 4 3 2\n");
    Write((path / "room.mtl").string(), "newmtl floor\nKd 0.5 0.5 0.5\n");
    return path.string();
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Write(Dir() + "/scene.json", std::string(reinterpret_cast<const char*>(data), size));
  try {
    sheer::Scene scene = sheer::LoadScene(Dir() + "/scene.json");
  } catch (const sheer::Error&) {
  }
  return 0;
}
