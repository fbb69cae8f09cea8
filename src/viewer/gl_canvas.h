// The OpenGL 3.3 core drawing of the viewer: the traced image as a texture scaled into a viewport,
// and the kd-tree view rasterised with a Z-buffer and no shading. Needs a current GL context.
#pragma once

#include <epoxy/gl.h>

#include <cstdint>
#include <vector>

#include "base/image.h"
#include "scene/scene.h"
#include "viewer/fly_camera.h"
#include "viewer/kdtree_view.h"

namespace sheer {

class GlCanvas {
 public:
  GlCanvas();
  ~GlCanvas();
  GlCanvas(const GlCanvas&) = delete;
  GlCanvas& operator=(const GlCanvas&) = delete;

  // The traced frame (linear radiance, shown sRGB encoded).
  void UploadImage(const Image& image);
  void DrawImage(const Viewport& viewport) const;

  void UploadKdView(const KdViewGeometry& geometry);
  // Draws the kd-tree view seen by `camera` with the aspect of the viewport; `far` bounds the depth range.
  void DrawKdView(const Viewport& viewport, const Camera& camera, float far) const;

  // Clears the whole framebuffer of width x height to the background colour.
  void Clear(int width, int height) const;
  // The framebuffer's pixels, RGBA8, row 0 at the top.
  std::vector<uint8_t> ReadPixels(int width, int height) const;

 private:
  struct Mesh {
    GLuint vao = 0, vbo = 0;
    GLsizei count = 0;
  };
  void Upload(Mesh* mesh, const std::vector<ColorVertex>& vertices);

  GLuint image_program_ = 0, color_program_ = 0;
  GLuint image_vao_ = 0, texture_ = 0;
  GLint mvp_location_ = -1, override_location_ = -1;
  Mesh triangles_, lines_, highlight_, markers_;
};

}  // namespace sheer
