// sheer render [SCENE]: a still (PNG or PFM) of a scene after the curtain has settled, or an
// animation (--frames A:B) as a PNG sequence and/or an H.264 video through ffmpeg.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "app/commands.h"
#include "app/scene_path.h"
#include "base/error.h"
#include "base/image.h"
#include "base/parallel.h"
#include "cloth/cloth.h"
#include "render/renderer.h"
#include "scene/load.h"

namespace sheer {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

struct RenderOptions {
  std::string scene;
  int width = 0;   // 0: the scene's
  int height = 0;  // 0: the scene's
  int depth = -1;  // -1: the scene's
  float exposure = 1.0f;
  float settle = 1.0f;
  std::string out;
  std::string frames;
  std::string video;
};

bool HasExtension(const std::string& path, const char* ext) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = char(std::tolower(c));
  return e == ext;
}

void WriteImage(const std::string& path, const Image& image) {
  fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  if (HasExtension(path, ".pfm"))
    WritePfm(path, image);
  else
    WritePng(path, image);
}

// out.png -> out_0012.png
std::string FramePath(const std::string& out, int frame) {
  fs::path p(out);
  char number[16];
  std::snprintf(number, sizeof(number), "_%04d", frame);
  return (p.parent_path() / (p.stem().string() + number + p.extension().string())).string();
}

// "A:B" -> [A, B)
void ParseFrames(const std::string& text, int* first, int* last) {
  size_t colon = text.find(':');
  char* end = nullptr;
  bool ok = colon != std::string::npos;
  if (ok) {
    *first = int(std::clamp(std::strtol(text.c_str(), &end, 10), -1l, 1l << 30));
    ok = end == text.c_str() + colon;
  }
  if (ok) {
    *last = int(std::clamp(std::strtol(text.c_str() + colon + 1, &end, 10), -1l, 1l << 30));
    ok = *end == 0 && colon + 1 < text.size();
  }
  // Frames before A are simulated too: B is capped at 1000000 (4.6 hours at 60 fps)
  if (!ok || *first < 0 || *last <= *first || *last > 1000000)
    throw Error("--frames takes A:B with 0 <= A < B <= 1000000 (frames A to B - 1), got '" + text + "'");
}

bool OnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::string dirs = path;
  size_t start = 0;
  while (start <= dirs.size()) {
    size_t end = dirs.find(':', start);
    if (end == std::string::npos) end = dirs.size();
    std::string dir = dirs.substr(start, end - start);
    if (!dir.empty() && access((dir + "/" + program).c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

// An ffmpeg process reading raw RGB frames on its standard input.
class VideoEncoder {
 public:
  VideoEncoder(const std::string& path, int width, int height, float fps) : path_(path) {
    if (!OnPath("ffmpeg")) throw Error("--video needs ffmpeg, which is not on the PATH (install ffmpeg)");
    fs::path parent = fs::path(path).parent_path();
    if (!parent.empty()) fs::create_directories(parent);
    std::string command = "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s " + std::to_string(width) + "x" +
                          std::to_string(height) + " -r " + std::to_string(fps) +
                          " -i - -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -pix_fmt yuv420p -crf 20 '" + path +
                          "'";
    pipe_ = popen(command.c_str(), "w");
    if (!pipe_) throw Error("cannot start ffmpeg for " + path);
  }
  ~VideoEncoder() {
    if (pipe_) pclose(pipe_);
  }
  void Write(const Image& image) {
    std::vector<uint8_t> rgba = ToRgba8(image);
    std::vector<uint8_t> rgb(size_t(image.width) * size_t(image.height) * 3);
    for (size_t i = 0; i * 3 < rgb.size(); ++i)
      for (int c = 0; c < 3; ++c) rgb[3 * i + c] = rgba[4 * i + c];
    if (std::fwrite(rgb.data(), 1, rgb.size(), pipe_) != rgb.size()) throw Error("ffmpeg stopped writing " + path_);
  }
  void Finish() {
    int status = pclose(pipe_);
    pipe_ = nullptr;
    if (status != 0) throw Error("ffmpeg failed to write " + path_);
  }

 private:
  std::string path_;
  FILE* pipe_ = nullptr;
};

// `Rendering: [+++++     ] (12.3s|4.5s)`: elapsed and remaining time; plain lines off a terminal.
class ProgressReporter {
 public:
  ProgressReporter(int total, const char* title) : total_(total), title_(title), tty_(isatty(fileno(stdout))) {}
  void Update(int done) {
    double elapsed = Seconds(start_, Clock::now());
    double remaining = done > 0 ? elapsed / done * (total_ - done) : 0;
    if (tty_) {
      const int width = 40;
      int filled = total_ > 0 ? done * width / total_ : width;
      std::printf("\r%s: [%s%s] (%.1fs|%.1fs)", title_, std::string(size_t(filled), '+').c_str(),
                  std::string(size_t(width - filled), ' ').c_str(), elapsed, remaining);
      if (done == total_) std::printf("\n");
    } else {
      std::printf("%s: %d/%d frames (%.1fs|%.1fs)\n", title_, done, total_, elapsed, remaining);
    }
    std::fflush(stdout);
  }

 private:
  int total_;
  const char* title_;
  bool tty_;
  Clock::time_point start_ = Clock::now();
};

void PrintTimings(const FrameTimings& t) {
  std::printf(
      "  cloth %.2f ms, refresh %.2f ms, build %.2f ms, trace %.2f ms, shade %.2f ms, resolve %.2f ms; %llu rays\n",
      t.cloth_ms, t.refresh_ms, t.build_ms, t.trace_ms, t.shade_ms, t.resolve_ms, (unsigned long long)t.rays);
}

int RunRender(const RenderOptions& o, const GlobalOptions& global) {
  int first = 0, last = 0;
  if (!o.frames.empty()) ParseFrames(o.frames, &first, &last);
  if (o.frames.empty() && !o.video.empty()) throw Error("--video needs --frames A:B");
  std::string path = o.scene.empty() ? DefaultScenePath() : o.scene;
  auto t0 = Clock::now();
  Scene scene = LoadScene(path);
  if (o.width > 0) scene.render.width = o.width;
  if (o.height > 0) scene.render.height = o.height;
  if (o.depth >= 0) scene.render.trace_depth = o.depth;
  BackendKind backend = ChooseBackend(global.backend.c_str());
  std::unique_ptr<Renderer> renderer = MakeRenderer(backend, scene);
  renderer->SetExposure(o.exposure);
  auto t1 = Clock::now();
  std::printf("sheer render: %s: %u triangles (%zu static", path.c_str(), renderer->TriangleCount(),
              scene.triangles.size());
  if (scene.curtain.enabled) std::printf(", curtain %dx%d particles", scene.curtain.columns, scene.curtain.rows);
  std::printf("), %zu light%s; %dx%d, depth %d, %s backend", scene.lights.size(), scene.lights.size() == 1 ? "" : "s",
              scene.render.width, scene.render.height, scene.render.trace_depth, BackendName(backend));
  if (backend == BackendKind::kCpu) std::printf(" (%d threads)", ThreadCount());
  std::printf("; loaded in %.2f s\n", Seconds(t0, t1));

  // Let the curtain settle; the last 1/60 s step is the measured frame
  if (scene.curtain.enabled && o.settle > 0) {
    float step = float(kClothStep);
    if (o.settle > step) renderer->Step(o.settle - step);
    renderer->Step(std::min(step, o.settle));
    std::printf("  settled the curtain for %.2f s in %.2f s\n", o.settle, Seconds(t1, Clock::now()));
  }

  // A still
  if (o.frames.empty()) {
    std::string out = o.out.empty() ? "render.png" : o.out;
    Image image;
    renderer->Render(scene.camera, &image);
    WriteImage(out, image);
    PrintTimings(renderer->Timings());
    if (renderer->Timings().nonfinite_pixels > 0)
      Warning(std::to_string(renderer->Timings().nonfinite_pixels) + " pixels were not finite (set to black)");
    std::printf("wrote %s\n", out.c_str());
    return 0;
  }

  // An animation at the scene's frame rate
  float dt = 1.0f / scene.animation.fps;
  bool write_png = !o.out.empty() || o.video.empty();
  std::string out = o.out.empty() ? "frame.png" : o.out;
  std::unique_ptr<VideoEncoder> video;
  if (!o.video.empty())
    video = std::make_unique<VideoEncoder>(o.video, scene.render.width, scene.render.height, scene.animation.fps);
  ProgressReporter progress(last - first, "Rendering");
  FrameTimings sum;
  int stepped = 0;  // frames that stepped the cloth (frame 0 shows the settled state)
  Image image;
  for (int frame = 0; frame < last; ++frame) {
    if (frame > 0) renderer->Step(dt);
    if (frame < first) continue;
    renderer->Render(scene.camera, &image);
    if (write_png) WriteImage(FramePath(out, frame), image);
    if (video) video->Write(image);
    FrameTimings t = renderer->Timings();
    if (frame > 0) {
      sum.cloth_ms += t.cloth_ms;
      sum.refresh_ms += t.refresh_ms;
      sum.build_ms += t.build_ms;
      ++stepped;
    }
    sum.trace_ms += t.trace_ms;
    sum.shade_ms += t.shade_ms;
    sum.resolve_ms += t.resolve_ms;
    sum.rays += t.rays;
    progress.Update(frame - first + 1);
  }
  if (video) video->Finish();
  int count = last - first;
  for (double* v : {&sum.cloth_ms, &sum.refresh_ms, &sum.build_ms}) *v /= std::max(stepped, 1);
  for (double* v : {&sum.trace_ms, &sum.shade_ms, &sum.resolve_ms}) *v /= count;
  sum.rays /= uint64_t(count);
  std::printf("mean per frame of %d:\n", count);
  PrintTimings(sum);
  if (write_png) std::printf("wrote %s ... %s\n", FramePath(out, first).c_str(), FramePath(out, last - 1).c_str());
  if (video) std::printf("wrote %s\n", o.video.c_str());
  return 0;
}

// A finite number in [lo, hi] (CLI11's Range lets NaN through).
CLI::Validator FiniteRange(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) {
        char* end = nullptr;
        double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != 0 || !std::isfinite(v) || v < lo || v > hi) {
          char message[96];
          std::snprintf(message, sizeof(message), "must be a finite number in [%g, %g], got ", lo, hi);
          return message + text;
        }
        return std::string();
      },
      "");
}

}  // namespace

CommandRunner AddRenderCommand(CLI::App& app) {
  auto* command = app.add_subcommand("render", "Render a scene (default: scenes/default.json) to an image or video");
  auto options = std::make_shared<RenderOptions>();
  auto global = std::make_shared<GlobalOptions>();
  command->add_option("scene", options->scene, "Scene file (.json) or OBJ model (default: scenes/default.json)");
  command->add_option("--width", options->width, "Image width (default: the scene's)")->check(CLI::Range(1, 16384));
  command->add_option("--height", options->height, "Image height (default: the scene's)")->check(CLI::Range(1, 16384));
  command->add_option("--depth", options->depth, "Trace depth: levels of reflection and transmission rays")
      ->check(CLI::Range(0, 64));
  command->add_option("--exposure", options->exposure, "Linear exposure scale before the sRGB clamp")
      ->check(FiniteRange(1e-6, 1e6))
      ->capture_default_str();
  command->add_option("--settle", options->settle, "Seconds of cloth simulation before the first frame")
      ->check(FiniteRange(0, 600))
      ->capture_default_str();
  command->add_option("--out", options->out, "Output image (.png or .pfm); with --frames, the sequence's name");
  command->add_option("--frames", options->frames, "Render frames A to B - 1 at the scene's frame rate (A:B)");
  command->add_option("--video", options->video, "With --frames: also encode an H.264 video (needs ffmpeg)");
  AddGlobalOptions(command, global.get());
  return [options, global]() -> int {
    ApplyGlobalOptions(*global);
    return RunRender(*options, *global);
  };
}

}  // namespace sheer
