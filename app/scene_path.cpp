#include "app/scene_path.h"

#include <filesystem>
#include <vector>

#include "base/error.h"

namespace sheer {

std::string DefaultScenePath() {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> candidates;
  if (!ec) candidates.push_back(exe.parent_path().parent_path() / "scenes" / "default.json");
  candidates.push_back(fs::path(SHEER_SOURCE_DIR) / "scenes" / "default.json");
  for (const fs::path& p : candidates)
    if (fs::exists(p)) return p.string();
  throw Error("the default scene scenes/default.json was not found (looked in " + candidates.front().string() +
              "); give a scene file");
}

}  // namespace sheer
