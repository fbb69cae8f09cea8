#include "viewer/gl_canvas.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <cstddef>
#include <string>

#include "base/error.h"

namespace sheer {

namespace {

// A full-viewport triangle; the image's row 0 is its top.
const char* kImageVertex = R"(#version 330 core
out vec2 uv;
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
  uv = vec2(p.x, 1.0 - p.y);
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";
const char* kImageFragment = R"(#version 330 core
in vec2 uv;
uniform sampler2D image;
out vec4 color;
void main() { color = texture(image, uv); }
)";

// Unshaded colour per vertex; `override_color` with alpha > 0 replaces it (the black edges).
const char* kColorVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 vertex_color;
uniform mat4 mvp;
out vec4 v_color;
void main() {
  v_color = vertex_color;
  gl_Position = mvp * vec4(position, 1.0);
}
)";
const char* kColorFragment = R"(#version 330 core
in vec4 v_color;
uniform vec4 override_color;
out vec4 color;
void main() { color = override_color.a > 0.0 ? override_color : v_color; }
)";

GLuint CompileShader(GLenum type, const char* source) {
  GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
    throw Error(std::string("viewer: shader does not compile: ") + log);
  }
  return shader;
}

GLuint LinkProgram(const char* vertex, const char* fragment) {
  GLuint vs = CompileShader(GL_VERTEX_SHADER, vertex), fs = CompileShader(GL_FRAGMENT_SHADER, fragment);
  GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetProgramInfoLog(program, sizeof(log), nullptr, log);
    throw Error(std::string("viewer: shader program does not link: ") + log);
  }
  return program;
}

}  // namespace

GlCanvas::GlCanvas() {
  image_program_ = LinkProgram(kImageVertex, kImageFragment);
  color_program_ = LinkProgram(kColorVertex, kColorFragment);
  mvp_location_ = glGetUniformLocation(color_program_, "mvp");
  override_location_ = glGetUniformLocation(color_program_, "override_color");
  glGenVertexArrays(1, &image_vao_);
  glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  for (Mesh* mesh : {&triangles_, &lines_, &highlight_, &markers_}) {
    glGenVertexArrays(1, &mesh->vao);
    glGenBuffers(1, &mesh->vbo);
    glBindVertexArray(mesh->vao);
    glBindBuffer(GL_ARRAY_BUFFER, mesh->vbo);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(ColorVertex), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(ColorVertex),
                          reinterpret_cast<const void*>(offsetof(ColorVertex, color)));
  }
  glBindVertexArray(0);
}

GlCanvas::~GlCanvas() {
  for (Mesh* mesh : {&triangles_, &lines_, &highlight_, &markers_}) {
    glDeleteBuffers(1, &mesh->vbo);
    glDeleteVertexArrays(1, &mesh->vao);
  }
  glDeleteTextures(1, &texture_);
  glDeleteVertexArrays(1, &image_vao_);
  glDeleteProgram(color_program_);
  glDeleteProgram(image_program_);
}

void GlCanvas::UploadImage(const Image& image) {
  std::vector<uint8_t> rgba = ToRgba8(image);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
}

void GlCanvas::DrawImage(const Viewport& viewport) const {
  glViewport(viewport.x, viewport.y, viewport.width, viewport.height);
  glDisable(GL_DEPTH_TEST);
  glUseProgram(image_program_);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glUniform1i(glGetUniformLocation(image_program_, "image"), 0);
  glBindVertexArray(image_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
}

void GlCanvas::Upload(Mesh* mesh, const std::vector<ColorVertex>& vertices) {
  glBindBuffer(GL_ARRAY_BUFFER, mesh->vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(ColorVertex)), vertices.data(), GL_STREAM_DRAW);
  mesh->count = GLsizei(vertices.size());
}

void GlCanvas::UploadKdView(const KdViewGeometry& geometry) {
  Upload(&triangles_, geometry.triangles);
  Upload(&lines_, geometry.lines);
  Upload(&highlight_, geometry.highlight);
  Upload(&markers_, geometry.markers);
}

void GlCanvas::DrawKdView(const Viewport& viewport, const Camera& camera, float far) const {
  glViewport(viewport.x, viewport.y, viewport.width, viewport.height);
  glEnable(GL_SCISSOR_TEST);
  glScissor(viewport.x, viewport.y, viewport.width, viewport.height);
  glClearColor(1.0f, 1.0f, 1.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);

  auto v = [](Vec3 p) { return glm::vec3(p.x, p.y, p.z); };
  float aspect = float(viewport.width) / float(viewport.height);
  glm::mat4 projection = glm::perspective(glm::radians(camera.fov_y), aspect, far * 1e-4f, far);
  glm::mat4 mvp = projection * glm::lookAt(v(camera.position), v(camera.target), v(camera.up));

  glUseProgram(color_program_);
  glUniformMatrix4fv(mvp_location_, 1, GL_FALSE, glm::value_ptr(mvp));
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);

  // Filled triangles pushed back, so their black edges and the node boxes on them stay visible
  glUniform4f(override_location_, 0, 0, 0, 0);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 1.0f);
  glBindVertexArray(triangles_.vao);
  glDrawArrays(GL_TRIANGLES, 0, triangles_.count);
  glDisable(GL_POLYGON_OFFSET_FILL);

  // Black edges
  glUniform4f(override_location_, kEdgeColor.r / 255.0f, kEdgeColor.g / 255.0f, kEdgeColor.b / 255.0f, 1.0f);
  glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
  glDrawArrays(GL_TRIANGLES, 0, triangles_.count);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);

  // Node boxes and axes
  glUniform4f(override_location_, 0, 0, 0, 0);
  glBindVertexArray(lines_.vao);
  glDrawArrays(GL_LINES, 0, lines_.count);

  // The picked ray's nodes and the light markers over everything
  glDisable(GL_DEPTH_TEST);
  glBindVertexArray(highlight_.vao);
  glDrawArrays(GL_LINES, 0, highlight_.count);
  glBindVertexArray(markers_.vao);
  glDrawArrays(GL_TRIANGLES, 0, markers_.count);
  glBindVertexArray(0);
}

void GlCanvas::Clear(int width, int height) const {
  glViewport(0, 0, width, height);
  glClearColor(0.12f, 0.12f, 0.12f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

std::vector<uint8_t> GlCanvas::ReadPixels(int width, int height) const {
  std::vector<uint8_t> bottom_up(size_t(width) * size_t(height) * 4), rgba(bottom_up.size());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
  size_t row = size_t(width) * 4;
  for (int y = 0; y < height; ++y)
    std::copy_n(bottom_up.data() + size_t(height - 1 - y) * row, row, rgba.data() + size_t(y) * row);
  for (size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 255;
  return rgba;
}

}  // namespace sheer
