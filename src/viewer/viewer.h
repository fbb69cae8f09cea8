// The interactive viewer (DESIGN.md section 8): a GLFW + OpenGL 3.3 core window showing the live
// traced frame beside the kd-tree view, with camera moves, keys and an ImGui panel.
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace sheer {

enum class ViewerLayout { kSide, kTraced, kKdTree };

struct ViewerOptions {
  std::string backend = "cpu";
  int window_width = 1400;
  int window_height = 560;
  ViewerLayout layout = ViewerLayout::kSide;
  bool panel = true;       // the ImGui panel
  std::string screenshot;  // where to save the window after `after` frames, then exit
  int after = 1;           // frames before the screenshot
  int frames = 0;          // exit after this many frames (0: run until closed)
  bool pick = false;       // pick the traced image's pixel (pick_x, pick_y) at the start
  float pick_x = 0, pick_y = 0;
  std::vector<std::string> keys;  // key names pressed before the first frame, after the pick (ParseKeyNames)
};

// The key bindings, one line each, for --help and the panel.
const char* ViewerKeyHelp();
// Key names of a --keys list, comma-separated: letters, "+", "-", "[", "]", ".", "comma", "f1",
// "f12", "left", "right", "up", "down", "escape". Throws sheer::Error naming an unknown key.
std::vector<std::string> ParseKeyNames(const std::string& list);

// Opens the window and runs until it is closed, Esc, or the frame count or screenshot is reached.
// The render size and trace depth come from scene.render. Returns the process exit code.
int RunViewer(const Scene& scene, const ViewerOptions& options);

}  // namespace sheer
