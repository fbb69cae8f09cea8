#include "viewer/viewer.h"

#include <epoxy/gl.h>

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "base/error.h"
#include "base/image.h"
#include "bsdf/params.h"
#include "render/renderer.h"
#include "viewer/fly_camera.h"
#include "viewer/gl_canvas.h"
#include "viewer/kdtree_view.h"

namespace sheer {

namespace {

struct KeyName {
  const char* name;
  int key;
};
const KeyName kKeyNames[] = {
    {"w", GLFW_KEY_W},
    {"a", GLFW_KEY_A},
    {"s", GLFW_KEY_S},
    {"d", GLFW_KEY_D},
    {"q", GLFW_KEY_Q},
    {"e", GLFW_KEY_E},
    {"p", GLFW_KEY_P},
    {"+", GLFW_KEY_EQUAL},
    {"-", GLFW_KEY_MINUS},
    {"[", GLFW_KEY_LEFT_BRACKET},
    {"]", GLFW_KEY_RIGHT_BRACKET},
    {"b", GLFW_KEY_B},
    {"k", GLFW_KEY_K},
    {"v", GLFW_KEY_V},
    {"l", GLFW_KEY_L},
    {"comma", GLFW_KEY_COMMA},
    {".", GLFW_KEY_PERIOD},
    {"f1", GLFW_KEY_F1},
    {"f12", GLFW_KEY_F12},
    {"left", GLFW_KEY_LEFT},
    {"right", GLFW_KEY_RIGHT},
    {"up", GLFW_KEY_UP},
    {"down", GLFW_KEY_DOWN},
    {"escape", GLFW_KEY_ESCAPE},
};

int KeyCode(const std::string& name) {
  for (const KeyName& k : kKeyNames)
    if (name == k.name) return k.key;
  return GLFW_KEY_UNKNOWN;
}

// Width of the panel at the window's left, in window coordinates.
constexpr float kPanelWidth = 340.0f;

std::string g_glfw_error;
void OnGlfwError(int, const char* message) { g_glfw_error = message; }

using Clock = std::chrono::steady_clock;
double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Everything the window's callbacks and the frame loop share.
struct ViewerState {
  Scene scene;
  ViewerOptions options;
  std::unique_ptr<Renderer> renderer;
  Camera camera;
  RenderSettings render;
  float move_step = 0.1f;
  bool paused = false;
  bool show_kdtree = true;    // K
  bool kdtree_alone = false;  // V: the kd-tree view alone instead of beside the traced image
  bool panel = true;
  KdViewFilter filter;
  PickedRay pick;
  bool pick_requested = false;
  double pick_x = 0, pick_y = 0;  // framebuffer pixels, origin at the bottom left
  bool dragging = false;
  double drag_x = 0, drag_y = 0;
  int screenshot_count = 0;
  bool screenshot_requested = false;
  bool quit = false;
  int selected_material = -1;
  Viewport traced_viewport, kdtree_viewport;
  Image image;
  Triangles triangles;
  std::vector<KdNode> nodes;
  Aabb tree_bounds;
  std::vector<KdNodeBox> boxes;
  KdViewGeometry geometry;
  double fps = 0;
  std::string status;  // the last backend switch, shown in the panel
};

void SwitchBackend(ViewerState* s) {
  BackendKind wanted = s->renderer->Backend() == BackendKind::kCuda ? BackendKind::kCpu : BackendKind::kCuda;
  BackendKind kind = ChooseBackend(BackendName(wanted));
  s->status = kind == wanted
                  ? std::string("switched to ") + BackendName(kind)
                  : std::string(BackendName(wanted)) + " is not available here; staying on " + BackendName(kind);
  if (kind == s->renderer->Backend()) return;
  s->renderer = MakeRenderer(kind, s->scene);
}

void HandleKey(ViewerState* s, int key, int mods) {
  float step = s->move_step * ((mods & GLFW_MOD_SHIFT) ? 5.0f : 1.0f);
  constexpr float kTurnStep = 0.05f;
  switch (key) {
    case GLFW_KEY_W:
      MoveCamera(&s->camera, step, 0, 0);
      break;
    case GLFW_KEY_S:
      MoveCamera(&s->camera, -step, 0, 0);
      break;
    case GLFW_KEY_A:
      MoveCamera(&s->camera, 0, -step, 0);
      break;
    case GLFW_KEY_D:
      MoveCamera(&s->camera, 0, step, 0);
      break;
    case GLFW_KEY_Q:
      MoveCamera(&s->camera, 0, 0, -step);
      break;
    case GLFW_KEY_E:
      MoveCamera(&s->camera, 0, 0, step);
      break;
    case GLFW_KEY_LEFT:
      TurnCamera(&s->camera, kTurnStep, 0);
      break;
    case GLFW_KEY_RIGHT:
      TurnCamera(&s->camera, -kTurnStep, 0);
      break;
    case GLFW_KEY_UP:
      TurnCamera(&s->camera, 0, kTurnStep);
      break;
    case GLFW_KEY_DOWN:
      TurnCamera(&s->camera, 0, -kTurnStep);
      break;
    case GLFW_KEY_P:
      s->paused = !s->paused;
      break;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD:
      s->scene.wind.speed += 0.25f;
      s->renderer->SetWindSpeed(s->scene.wind.speed);
      break;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT:
      s->scene.wind.speed = std::max(0.0f, s->scene.wind.speed - 0.25f);
      s->renderer->SetWindSpeed(s->scene.wind.speed);
      break;
    case GLFW_KEY_LEFT_BRACKET:
      s->render.trace_depth = std::max(0, s->render.trace_depth - 1);
      break;
    case GLFW_KEY_RIGHT_BRACKET:
      s->render.trace_depth = std::min(16, s->render.trace_depth + 1);
      break;
    case GLFW_KEY_B:
      SwitchBackend(s);
      break;
    case GLFW_KEY_K:
      s->show_kdtree = !s->show_kdtree;
      break;
    case GLFW_KEY_V:
      s->kdtree_alone = !s->kdtree_alone;
      break;
    case GLFW_KEY_L:
      s->filter.leaves_only = !s->filter.leaves_only;
      break;
    case GLFW_KEY_COMMA:
      s->filter.max_depth = std::max(-1, s->filter.max_depth - 1);
      break;
    case GLFW_KEY_PERIOD:
      s->filter.max_depth = std::min(64, s->filter.max_depth + 1);
      break;
    case GLFW_KEY_F1:
      s->panel = !s->panel;
      break;
    case GLFW_KEY_F12:
      s->screenshot_requested = true;
      break;
    case GLFW_KEY_ESCAPE:
      s->quit = true;
      break;
    default:
      break;
  }
}

ViewerState* State(GLFWwindow* window) { return static_cast<ViewerState*>(glfwGetWindowUserPointer(window)); }

void OnKey(GLFWwindow* window, int key, int, int action, int mods) {
  if (action == GLFW_RELEASE || ImGui::GetIO().WantCaptureKeyboard) return;
  HandleKey(State(window), key, mods);
}

// Window coordinates (origin top left) to framebuffer pixels (origin bottom left).
void CursorToFramebuffer(GLFWwindow* window, double x, double y, double* fx, double* fy) {
  int ww, wh, fw, fh;
  glfwGetWindowSize(window, &ww, &wh);
  glfwGetFramebufferSize(window, &fw, &fh);
  *fx = x * fw / std::max(1, ww);
  *fy = fh - y * fh / std::max(1, wh);
}

void OnMouseButton(GLFWwindow* window, int button, int action, int) {
  ViewerState* s = State(window);
  if (ImGui::GetIO().WantCaptureMouse && action == GLFW_PRESS) return;
  double x, y;
  glfwGetCursorPos(window, &x, &y);
  if (button == GLFW_MOUSE_BUTTON_LEFT) {
    s->dragging = action == GLFW_PRESS;
    s->drag_x = x;
    s->drag_y = y;
  } else if (button == GLFW_MOUSE_BUTTON_RIGHT && action == GLFW_PRESS) {
    CursorToFramebuffer(window, x, y, &s->pick_x, &s->pick_y);
    s->pick_requested = true;
  }
}

void OnCursor(GLFWwindow* window, double x, double y) {
  ViewerState* s = State(window);
  if (!s->dragging) return;
  constexpr float kRadiansPerPixel = 0.004f;
  TurnCamera(&s->camera, -float(x - s->drag_x) * kRadiansPerPixel, -float(y - s->drag_y) * kRadiansPerPixel);
  s->drag_x = x;
  s->drag_y = y;
}

// The ray through pixel (x, y) of the traced image and the distance to what it hits.
void PickPixel(ViewerState* s, float x, float y) {
  s->pick.ray = CameraRay(s->camera, s->render.width, s->render.height, x, y);
  s->triangles = s->renderer->CopyTriangles();
  s->pick.t_hit = ClosestHitDistance(s->triangles, s->pick.ray);
  s->pick.valid = true;
}

// A click on the traced image or the kd-tree view picks the pixel under it; elsewhere clears.
void PickClicked(ViewerState* s) {
  s->pick_requested = false;
  s->pick = PickedRay();
  for (const Viewport* v : {&s->traced_viewport, &s->kdtree_viewport})
    if (v->width > 0 && v->Contains(s->pick_x, s->pick_y))
      PickPixel(s, float((s->pick_x - v->x) / v->width * s->render.width) - 0.5f,
                float((v->y + v->height - s->pick_y) / v->height * s->render.height) - 0.5f);
}

void SaveScreenshot(const std::string& path, const GlCanvas& canvas, int width, int height) {
  WritePngRgba8(path, width, height, canvas.ReadPixels(width, height));
  std::printf("sheer: wrote %s (%dx%d)\n", path.c_str(), width, height);
}

// Sliders of one woven material; true where one changed.
bool WovenMaterialControls(Material* m) {
  bool changed = false;
  changed |= ImGui::ColorEdit3("colour", &m->color.x);
  changed |= ImGui::SliderFloat("roughness r", &m->roughness, 0.02f, 1.0f);
  changed |= ImGui::SliderFloat("ior n2", &m->ior, 1.0f, 3.0f);
  changed |= ImGui::SliderFloat("warp cover d_w", &m->woven.warp_cover, 0.0f, 0.99f);
  changed |= ImGui::SliderFloat("weft cover d_f", &m->woven.weft_cover, 0.0f, 0.99f);
  changed |= ImGui::SliderFloat("thickness ratio s", &m->woven.thickness_ratio, 0.0f, 10.0f);
  changed |= ImGui::ColorEdit3("Tb0", &m->woven.tb0.x);
  changed |= ImGui::SliderFloat("t_ms", &m->woven.t_ms, 0.0f, 1.0f);
  changed |= ImGui::SliderFloat("k_a", &m->woven.k_a, 0.0f, 1.0f);
  ImGui::Text("k_t = %.3f", (1 - m->woven.warp_cover) * (1 - m->woven.weft_cover));
  return changed;
}

void Panel(ViewerState* s, const FrameTimings& t) {
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth, ImGui::GetIO().DisplaySize.y));
  ImGui::Begin("Sheer", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  ImGui::PushItemWidth(kPanelWidth * 0.5f);
  ImGui::Text("%s backend, %u triangles, %u kd-tree nodes", BackendName(s->renderer->Backend()),
              s->renderer->TriangleCount(), t.kd_nodes);
  ImGui::Text("%.2f fps  (%dx%d, depth %d)", s->fps, s->render.width, s->render.height, s->render.trace_depth);
  ImGui::Text("cloth %.1f ms  build %.1f ms", t.cloth_ms + t.refresh_ms, t.build_ms);
  ImGui::Text("trace %.1f ms  shade %.1f ms", t.trace_ms, t.shade_ms + t.resolve_ms);
  if (!s->status.empty()) ImGui::TextUnformatted(s->status.c_str());
  if (ImGui::CollapsingHeader("Frame", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::Checkbox("pause cloth (P)", &s->paused);
    if (ImGui::SliderFloat("wind m/s (+ -)", &s->scene.wind.speed, 0.0f, 10.0f))
      s->renderer->SetWindSpeed(s->scene.wind.speed);
    ImGui::SliderInt("trace depth ([ ])", &s->render.trace_depth, 0, 16);
  }
  if (ImGui::CollapsingHeader("kd-tree view", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::Checkbox("show (K)", &s->show_kdtree);
    ImGui::SameLine();
    ImGui::Checkbox("alone (V)", &s->kdtree_alone);
    ImGui::Checkbox("only leaves (L)", &s->filter.leaves_only);
    ImGui::SliderInt("depth limit (, .)", &s->filter.max_depth, -1, 64);
    if (s->pick.valid && ImGui::Button("clear picked ray")) s->pick = PickedRay();
  }
  if (ImGui::CollapsingHeader("Woven material", ImGuiTreeNodeFlags_DefaultOpen)) {
    std::vector<int> woven;
    for (size_t i = 0; i < s->scene.materials.size(); ++i)
      if (s->scene.materials[i].type == MaterialType::kWoven) woven.push_back(int(i));
    if (woven.empty()) {
      ImGui::TextUnformatted("(the scene has no woven material)");
    } else {
      if (std::find(woven.begin(), woven.end(), s->selected_material) == woven.end()) s->selected_material = woven[0];
      auto name = [&](int i) { return s->scene.material_names[size_t(i)].c_str(); };
      if (ImGui::BeginCombo("material", name(s->selected_material))) {
        for (int i : woven)
          if (ImGui::Selectable(name(i), i == s->selected_material)) s->selected_material = i;
        ImGui::EndCombo();
      }
      Material& m = s->scene.materials[size_t(s->selected_material)];
      if (WovenMaterialControls(&m) && ValidateMaterial(m).empty())
        s->renderer->SetMaterial(uint32_t(s->selected_material), m);
    }
  }
  if (ImGui::CollapsingHeader("Keys")) ImGui::TextUnformatted(ViewerKeyHelp());
  ImGui::PopItemWidth();
  ImGui::End();
}

// Splits the framebuffer right of the panel between the traced image and the kd-tree view, each
// fitted to the render aspect.
void LayOut(ViewerState* s, int panel_width, int width, int height) {
  Viewport whole = {panel_width, 0, std::max(1, width - panel_width), height};
  s->traced_viewport = Viewport();
  s->kdtree_viewport = Viewport();
  if (!s->show_kdtree) {
    s->traced_viewport = FitAspect(whole, s->render.width, s->render.height);
  } else if (s->kdtree_alone) {
    s->kdtree_viewport = FitAspect(whole, s->render.width, s->render.height);
  } else {
    int half = whole.width / 2;
    s->traced_viewport = FitAspect({whole.x, 0, half, height}, s->render.width, s->render.height);
    s->kdtree_viewport = FitAspect({whole.x + half, 0, whole.width - half, height}, s->render.width, s->render.height);
  }
}

// The distance to the farthest corner of the scene bounds, for the depth range.
float FarDistance(const Camera& camera, const Aabb& bounds) {
  float far = 1.0f;
  for (int i = 0; i < 8; ++i) {
    Vec3 c(i & 1 ? bounds.hi.x : bounds.lo.x, i & 2 ? bounds.hi.y : bounds.lo.y, i & 4 ? bounds.hi.z : bounds.lo.z);
    far = std::max(far, Length(c - camera.position));
  }
  return 2.0f * far;
}

struct GlfwLibrary {
  GLFWwindow* window = nullptr;
  bool imgui = false;
  ~GlfwLibrary() {
    if (imgui) {
      ImGui_ImplOpenGL3_Shutdown();
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
    if (window) glfwDestroyWindow(window);
    glfwTerminate();
  }
};

}  // namespace

const char* ViewerKeyHelp() {
  return "W/S A/D Q/E   move forward/back, left/right, down/up (Shift: faster)\n"
         "left drag     turn the camera (arrow keys: turn in steps)\n"
         "right click   pick a pixel: the nodes its ray visits turn orange\n"
         "P             pause/resume the cloth\n"
         "+ / -         wind stronger/weaker (the curtain restarts from rest)\n"
         "[ / ]         trace depth down/up\n"
         "B             switch backend (cpu/cuda)\n"
         "K             show/hide the kd-tree view\n"
         "V             kd-tree view alone or beside the traced image\n"
         "L             kd-tree view: only leaves\n"
         ", / .         kd-tree view: depth limit down/up\n"
         "F1            show/hide this panel\n"
         "F12           save a screenshot (sheer-view-N.png)\n"
         "Esc           quit";
}

std::vector<std::string> ParseKeyNames(const std::string& list) {
  std::vector<std::string> names;
  size_t start = 0;
  while (start <= list.size()) {
    size_t comma = std::min(list.find(',', start), list.size());
    std::string name = list.substr(start, comma - start);
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (!name.empty()) {
      if (KeyCode(name) == GLFW_KEY_UNKNOWN) throw Error("--keys: unknown key '" + name + "'");
      names.push_back(name);
    }
    start = comma + 1;
  }
  return names;
}

int RunViewer(const Scene& scene, const ViewerOptions& options) {
  std::vector<int> injected;
  for (const std::string& name : options.keys) {
    int key = KeyCode(name);
    if (key == GLFW_KEY_UNKNOWN) throw Error("--keys: unknown key '" + name + "'");
    injected.push_back(key);
  }
  auto state = std::make_unique<ViewerState>();
  ViewerState* s = state.get();
  s->scene = scene;
  s->options = options;
  s->camera = scene.camera;
  s->render = scene.render;
  s->panel = options.panel;
  s->show_kdtree = options.layout != ViewerLayout::kTraced;
  s->kdtree_alone = options.layout == ViewerLayout::kKdTree;
  Aabb bounds = scene.Bounds();
  s->move_step = bounds.Empty() ? 0.1f : 0.02f * MaxComponent(bounds.Extent());

  // Window and OpenGL 3.3 core context
  glfwSetErrorCallback(OnGlfwError);
  GlfwLibrary glfw;
  if (!glfwInit())
    throw Error("view: cannot open a display (" + g_glfw_error +
                "); on a machine without one run it under `xvfb-run -a sheer view`");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfw.window = glfwCreateWindow(options.window_width, options.window_height, "Sheer", nullptr, nullptr);
  if (!glfw.window) throw Error("view: cannot create an OpenGL 3.3 core window (" + g_glfw_error + ")");
  glfwMakeContextCurrent(glfw.window);
  glfwSwapInterval(0);
  glfwSetWindowUserPointer(glfw.window, s);
  glfwSetKeyCallback(glfw.window, OnKey);
  glfwSetMouseButtonCallback(glfw.window, OnMouseButton);
  glfwSetCursorPosCallback(glfw.window, OnCursor);

  // ImGui chains the callbacks installed above
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(glfw.window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  glfw.imgui = true;

  GlCanvas canvas;
  s->renderer = MakeRenderer(ChooseBackend(options.backend.c_str()), scene);
  if (options.pick) PickPixel(s, options.pick_x, options.pick_y);
  for (int key : injected) HandleKey(s, key, 0);

  const float dt = 1.0f / std::max(1.0f, scene.animation.fps);
  int frame = 0;
  double total_ms = 0;
  while (!glfwWindowShouldClose(glfw.window) && !s->quit) {
    Clock::time_point frame_start = Clock::now();
    glfwPollEvents();
    int width, height;
    glfwGetFramebufferSize(glfw.window, &width, &height);
    // Minimised: nothing to draw, the cloth waits
    if (width <= 0 || height <= 0) {
      glfwWaitEventsTimeout(0.1);
      continue;
    }
    if (!s->paused) s->renderer->Step(dt);
    int window_width, window_height;
    glfwGetWindowSize(glfw.window, &window_width, &window_height);
    int panel_width = s->panel ? int(kPanelWidth * width / std::max(1, window_width)) : 0;
    LayOut(s, panel_width, width, height);
    if (s->pick_requested) PickClicked(s);

    // Traced frame
    if (s->traced_viewport.width > 0) {
      s->renderer->SetResolution(s->render.width, s->render.height);
      s->renderer->SetTraceDepth(s->render.trace_depth);
      s->renderer->Render(s->camera, &s->image);
      canvas.UploadImage(s->image);
    }
    // kd-tree view of the tree rebuilt this frame
    if (s->kdtree_viewport.width > 0) {
      s->triangles = s->renderer->CopyTriangles();
      s->renderer->CopyTree(&s->nodes, &s->tree_bounds);
      KdNodeBoxes(s->nodes.data(), uint32_t(s->nodes.size()), s->tree_bounds, &s->boxes);
      BuildKdViewGeometry(s->triangles, s->scene.materials, s->boxes, s->filter, s->pick, s->scene.lights, bounds,
                          &s->geometry);
      canvas.UploadKdView(s->geometry);
    }

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    if (s->panel) Panel(s, s->renderer->Timings());
    ImGui::Render();

    canvas.Clear(width, height);
    if (s->traced_viewport.width > 0) canvas.DrawImage(s->traced_viewport);
    if (s->kdtree_viewport.width > 0) canvas.DrawKdView(s->kdtree_viewport, s->camera, FarDistance(s->camera, bounds));
    glViewport(0, 0, width, height);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

    ++frame;
    if (s->screenshot_requested) {
      s->screenshot_requested = false;
      SaveScreenshot("sheer-view-" + std::to_string(s->screenshot_count++) + ".png", canvas, width, height);
    }
    bool done = options.frames > 0 && frame >= options.frames;
    if (!options.screenshot.empty() && frame >= options.after) {
      SaveScreenshot(options.screenshot, canvas, width, height);
      done = true;
    }
    glfwSwapBuffers(glfw.window);
    double ms = MillisecondsSince(frame_start);
    total_ms += ms;
    s->fps = s->fps == 0 ? 1000.0 / ms : 0.8 * s->fps + 0.2 * 1000.0 / ms;
    if (done) break;
  }
  if (frame > 0)
    std::printf("sheer view: %d frames, %.1f ms per frame (%.2f fps) on the %s backend\n", frame, total_ms / frame,
                1000.0 * frame / total_ms, BackendName(s->renderer->Backend()));
  return 0;
}

}  // namespace sheer
