// sheer view [SCENE]: the interactive viewer, the traced frame beside the kd-tree view.
#include <cstdio>
#include <memory>
#include <string>

#include "app/commands.h"
#include "app/scene_path.h"
#include "base/error.h"
#include "scene/load.h"
#if SHEER_HAS_VIEWER
#include "viewer/viewer.h"
#endif

namespace sheer {

namespace {

struct ViewCommandOptions {
  std::string scene;
  int width = 0;   // 0: the scene's
  int height = 0;  // 0: the scene's
  int depth = -1;  // -1: the scene's
  std::string window = "1400x560";
  std::string layout = "side";
  bool kdtree = false;
  bool no_panel = false;
  std::string screenshot;
  int after = 1;
  int frames = 0;
  std::string keys;
  std::vector<float> pick;
};

#if SHEER_HAS_VIEWER
// "WxH" -> width, height
void ParseSize(const std::string& text, int* width, int* height) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' || w < 16 || h < 16 || w > 16384 ||
      h > 16384)
    throw Error("--window takes WIDTHxHEIGHT between 16 and 16384, got '" + text + "'");
  *width = w;
  *height = h;
}

int RunView(const ViewCommandOptions& o, const GlobalOptions& global) {
  ViewerOptions v;
  v.backend = global.backend;
  ParseSize(o.window, &v.window_width, &v.window_height);
  v.layout = o.layout == "traced"   ? ViewerLayout::kTraced
             : o.layout == "kdtree" ? ViewerLayout::kKdTree
                                    : ViewerLayout::kSide;
  if (o.kdtree) v.layout = ViewerLayout::kKdTree;
  v.panel = !o.no_panel;
  v.screenshot = o.screenshot;
  v.after = o.after;
  v.frames = o.frames;
  v.keys = ParseKeyNames(o.keys);
  if (!o.pick.empty()) {
    v.pick = true;
    v.pick_x = o.pick[0];
    v.pick_y = o.pick[1];
  }
  Scene scene = LoadScene(o.scene.empty() ? DefaultScenePath() : o.scene);
  if (o.width > 0) scene.render.width = o.width;
  if (o.height > 0) scene.render.height = o.height;
  if (o.depth >= 0) scene.render.trace_depth = o.depth;
  return RunViewer(scene, v);
}
#endif

}  // namespace

CommandRunner AddViewCommand(CLI::App& app) {
  auto* command = app.add_subcommand("view", "Interactive viewer: the live traced frame beside the kd-tree view");
  auto options = std::make_shared<ViewCommandOptions>();
  auto global = std::make_shared<GlobalOptions>();
  command->add_option("scene", options->scene, "Scene file (.json) or OBJ model (default: scenes/default.json)");
  command->add_option("--width", options->width, "Render width (default: the scene's)")->check(CLI::Range(1, 16384));
  command->add_option("--height", options->height, "Render height (default: the scene's)")->check(CLI::Range(1, 16384));
  command->add_option("--depth", options->depth, "Trace depth (default: the scene's)")->check(CLI::Range(0, 16));
  command->add_option("--window", options->window, "Window size WIDTHxHEIGHT")->capture_default_str();
  command->add_option("--layout", options->layout, "Traced image and kd-tree view side by side, or one alone")
      ->check(CLI::IsMember({"side", "traced", "kdtree"}))
      ->capture_default_str();
  command->add_flag("--kdtree", options->kdtree, "Start with the kd-tree view alone (--layout kdtree)");
  command->add_flag("--no-panel", options->no_panel, "Start without the ImGui panel (F1 shows it)");
  command->add_option("--screenshot", options->screenshot, "Save the window as PNG after --after frames, then exit");
  command->add_option("--after", options->after, "Frames before the --screenshot")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  command->add_option("--frames", options->frames, "Exit after this many frames (0: run until closed)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  command->add_option("--keys", options->keys, "Keys pressed before the first frame, comma-separated (\"w,w,p,]\")");
  command->add_option("--pick", options->pick, "Pick the traced image's pixel X Y at the start (as a right click)")
      ->expected(2);
  AddGlobalOptions(command, global.get());
#if SHEER_HAS_VIEWER
  command->footer(std::string("Keys:\n") + ViewerKeyHelp());
#endif
  return [options, global]() -> int {
    ApplyGlobalOptions(*global);
#if SHEER_HAS_VIEWER
    return RunView(*options, *global);
#else
    throw Error("this build has no viewer (configured with -DSHEER_VIEWER=OFF)");
#endif
  };
}

}  // namespace sheer
