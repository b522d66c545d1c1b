#include "sim/render/renderer.hpp"

#include <epoxy/gl.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "engine/core/error.hpp"

namespace eta::sim {
namespace {

constexpr const char* kMeshVertexShader = R"(#version 330 core
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_projection;
uniform mat3 u_normal_matrix;
uniform vec3 u_light_direction;
uniform vec3 u_eye;
uniform float u_ambient;
uniform float u_diffuse;
uniform float u_specular;
out vec3 v_world_position;
out float v_shade;
out float v_highlight;
// Lighting per vertex (Gouraud): on llvmpipe per-fragment lighting cost ~6 ms of a 640x480 frame.
void main() {
  vec4 world = u_model * vec4(in_position, 1.0);
  v_world_position = world.xyz;
  vec3 n = normalize(u_normal_matrix * in_normal);
  vec3 to_light = normalize(-u_light_direction);
  vec3 to_eye = normalize(u_eye - world.xyz);
  if (dot(n, to_eye) < 0.0) n = -n;  // two-sided lighting for thin or open meshes
  v_shade = u_ambient + u_diffuse * max(dot(n, to_light), 0.0);
  v_highlight = u_specular * pow(max(dot(reflect(-to_light, n), to_eye), 0.0), 24.0);
  gl_Position = u_projection * u_view * world;
}
)";

constexpr const char* kMeshFragmentShader = R"(#version 330 core
in vec3 v_world_position;
in float v_shade;
in float v_highlight;
uniform vec3 u_colour;
uniform uint u_instance_id;
uniform int u_pattern;
uniform float u_pattern_scale;
uniform bool u_id_in_alpha;
// The instance id travels in the alpha byte: one RGBA8 read gives colour and ids (a second colour
// attachment made llvmpipe's depth read-back ~8 ms slower, measured).
layout(location = 0) out vec4 out_colour;

float hash(vec2 p) { return fract(sin(dot(p, vec2(127.1, 311.7))) * 43758.5453); }

vec3 surface_colour() {
  if (u_pattern == 0) return u_colour;
  vec2 p = v_world_position.xy / u_pattern_scale;
  if (u_pattern == 1) {
    float tile = mod(floor(p.x) + floor(p.y), 2.0);
    float grain = hash(floor(p * 10.0)) * 0.12;  // blocky cloth grain, one hash a fragment
    return u_colour * (0.78 + 0.22 * tile) + vec3(grain - 0.06);
  }
  float streak = sin(p.x * 6.2831 + 2.0 * sin(p.y * 0.9));
  float fine = hash(vec2(floor(p.x * 14.0), floor(p.y * 0.5)));
  return u_colour * (0.82 + 0.12 * streak + 0.10 * fine);
}

void main() {
  float alpha = u_id_in_alpha ? float(u_instance_id) / 255.0 : 1.0;
  out_colour = vec4(clamp(surface_colour() * v_shade + vec3(v_highlight), 0.0, 1.0), alpha);
}
)";

// Textured meshes (user meshes with an MTL map_Kd) use their own program, so the untextured path
// above stays exactly as it was (goldens compare its bytes). Lighting as in kMeshVertexShader.
constexpr const char* kTexturedVertexShader = R"(#version 330 core
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_texcoord;
uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_projection;
uniform mat3 u_normal_matrix;
uniform vec3 u_light_direction;
uniform vec3 u_eye;
uniform float u_ambient;
uniform float u_diffuse;
uniform float u_specular;
out float v_shade;
out float v_highlight;
out vec2 v_texcoord;
void main() {
  vec4 world = u_model * vec4(in_position, 1.0);
  vec3 n = normalize(u_normal_matrix * in_normal);
  vec3 to_light = normalize(-u_light_direction);
  vec3 to_eye = normalize(u_eye - world.xyz);
  if (dot(n, to_eye) < 0.0) n = -n;
  v_shade = u_ambient + u_diffuse * max(dot(n, to_light), 0.0);
  v_highlight = u_specular * pow(max(dot(reflect(-to_light, n), to_eye), 0.0), 24.0);
  // The image is uploaded top row first; OBJ texture coordinates count v from the bottom.
  v_texcoord = vec2(in_texcoord.x, 1.0 - in_texcoord.y);
  gl_Position = u_projection * u_view * world;
}
)";

constexpr const char* kTexturedFragmentShader = R"(#version 330 core
in float v_shade;
in float v_highlight;
in vec2 v_texcoord;
uniform sampler2D u_texture;
uniform uint u_instance_id;
uniform bool u_id_in_alpha;
layout(location = 0) out vec4 out_colour;
void main() {
  float alpha = u_id_in_alpha ? float(u_instance_id) / 255.0 : 1.0;
  vec3 albedo = texture(u_texture, v_texcoord).rgb;
  out_colour = vec4(clamp(albedo * v_shade + vec3(v_highlight), 0.0, 1.0), alpha);
}
)";

constexpr const char* kLineVertexShader = R"(#version 330 core
layout(location = 0) in vec3 in_position;
uniform mat4 u_view;
uniform mat4 u_projection;
void main() { gl_Position = u_projection * u_view * vec4(in_position, 1.0); }
)";

constexpr const char* kLineFragmentShader = R"(#version 330 core
uniform vec3 u_colour;
uniform bool u_id_in_alpha;
layout(location = 0) out vec4 out_colour;
void main() { out_colour = vec4(u_colour, u_id_in_alpha ? 0.0 : 1.0); }
)";

GLuint CompileShader(GLenum type, const char* source, const char* label) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
    glDeleteShader(shader);
    Fail(ErrorKind::kRuntime, std::string("shader ") + label,
         std::string("compile failed: ") + log);
  }
  return shader;
}

GLuint LinkProgram(const char* vertex, const char* fragment, const char* label) {
  const GLuint vs = CompileShader(GL_VERTEX_SHADER, vertex, label);
  const GLuint fs = CompileShader(GL_FRAGMENT_SHADER, fragment, label);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetProgramInfoLog(program, sizeof(log), nullptr, log);
    glDeleteProgram(program);
    Fail(ErrorKind::kRuntime, std::string("shader program ") + label,
         std::string("link failed: ") + log);
  }
  return program;
}

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei index_count = 0;
  GLuint texture = 0;  // 0: drawn in the item's colour
};

// Uniform locations of a mesh program, looked up once per frame.
struct MeshUniforms {
  GLint model = -1, normal_matrix = -1, colour = -1, instance_id = -1, pattern = -1,
        pattern_scale = -1;
};

// A mesh's image as a mipmapped, repeating GL texture; larger than the GL limit -> shrunk to fit.
GLuint UploadTexture(const MeshTexture& image) {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  cv::Mat pixels(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.rgb.data()));
  cv::Mat shrunk;
  if (max_size > 0 && std::max(image.width, image.height) > max_size) {
    const double factor = static_cast<double>(max_size) / std::max(image.width, image.height);
    cv::resize(pixels, shrunk, cv::Size(), factor, factor, cv::INTER_AREA);
    pixels = shrunk;
  }
  GLuint texture = 0;
  glGenTextures(1, &texture);
  glBindTexture(GL_TEXTURE_2D, texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, pixels.cols, pixels.rows, 0, GL_RGB, GL_UNSIGNED_BYTE,
               pixels.data);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  glBindTexture(GL_TEXTURE_2D, 0);
  return texture;
}

}  // namespace

struct Renderer::Impl {
  GLuint mesh_program = 0;
  GLuint textured_program = 0;
  GLuint line_program = 0;
  GLuint line_vao = 0, line_vbo = 0;
  std::vector<GpuMesh> meshes;
  GLuint framebuffer = 0, colour_texture = 0, depth_texture = 0;
  int target_width = 0, target_height = 0;
  std::vector<float> depth_scratch;
  cv::Mat rgba_scratch;

  void EnsureTarget(int width, int height) {
    if (width == target_width && height == target_height && framebuffer != 0) return;
    ReleaseTarget();
    glGenFramebuffers(1, &framebuffer);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    const auto make_texture = [&](GLuint* texture, GLint internal, GLenum format, GLenum type,
                                  GLenum attachment, GLint filter) {
      glGenTextures(1, texture);
      glBindTexture(GL_TEXTURE_2D, *texture);
      glTexImage2D(GL_TEXTURE_2D, 0, internal, width, height, 0, format, type, nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
      glFramebufferTexture2D(GL_FRAMEBUFFER, attachment, GL_TEXTURE_2D, *texture, 0);
    };
    make_texture(&colour_texture, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, GL_COLOR_ATTACHMENT0,
                 GL_LINEAR);
    make_texture(&depth_texture, GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT,
                 GL_DEPTH_ATTACHMENT, GL_NEAREST);
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0};
    glDrawBuffers(1, buffers);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      Fail(ErrorKind::kResource, "renderer",
           "offscreen framebuffer incomplete (status 0x" + std::to_string(status) + ")");
    }
    target_width = width;
    target_height = height;
  }

  void ReleaseTarget() {
    if (framebuffer) glDeleteFramebuffers(1, &framebuffer);
    for (GLuint* t : {&colour_texture, &depth_texture}) {
      if (*t) glDeleteTextures(1, t);
      *t = 0;
    }
    framebuffer = 0;
    target_width = target_height = 0;
  }

  void Draw(const std::vector<DrawItem>& items, const std::vector<LineBatch>& lines,
            const RenderRequest& request, bool id_in_alpha) {
    const Intrinsics& k = request.intrinsics;
    if (!k.Valid()) Fail(ErrorKind::kInvalid, "render request", "invalid camera intrinsics");
    if (k.width > 8192 || k.height > 8192) {
      Fail(ErrorKind::kResource, "render request",
           "image size " + std::to_string(k.width) + "x" + std::to_string(k.height) +
               " exceeds the 8192x8192 limit");
    }
    EnsureTarget(k.width, k.height);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    glViewport(0, 0, k.width, k.height);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    const float background[4] = {request.light.background.x(), request.light.background.y(),
                                 request.light.background.z(), id_in_alpha ? 0.0f : 1.0f};
    const float far_depth = 1.0f;
    glClearBufferfv(GL_COLOR, 0, background);
    glClearBufferfv(GL_DEPTH, 0, &far_depth);

    const Eigen::Matrix4f projection = OpenGlProjection(k, request.near_m, request.far_m);
    const Eigen::Matrix4f view = OpenGlView(request.pose);
    const Eigen::Vector3f eye = request.pose.position().cast<float>();
    const Eigen::Vector3f light = request.light.direction.normalized();

    // Per-frame uniforms of a mesh program; the textured one is set up only when a textured
    // item is drawn, so frames without one issue the same GL calls as before textures existed.
    const auto begin_program = [&](GLuint program) {
      glUseProgram(program);
      const auto loc = [&](const char* name) { return glGetUniformLocation(program, name); };
      glUniformMatrix4fv(loc("u_view"), 1, GL_FALSE, view.data());
      glUniformMatrix4fv(loc("u_projection"), 1, GL_FALSE, projection.data());
      glUniform3fv(loc("u_light_direction"), 1, light.data());
      glUniform3fv(loc("u_eye"), 1, eye.data());
      glUniform1f(loc("u_ambient"), request.light.ambient);
      glUniform1f(loc("u_diffuse"), request.light.diffuse);
      glUniform1f(loc("u_specular"), request.light.specular);
      glUniform1i(loc("u_id_in_alpha"), id_in_alpha ? 1 : 0);
      MeshUniforms uniforms;
      uniforms.normal_matrix = loc("u_normal_matrix");
      uniforms.model = loc("u_model");
      uniforms.colour = loc("u_colour");
      uniforms.instance_id = loc("u_instance_id");
      uniforms.pattern = loc("u_pattern");
      uniforms.pattern_scale = loc("u_pattern_scale");
      if (program == textured_program) glUniform1i(loc("u_texture"), 0);
      return uniforms;
    };
    GLuint current_program = mesh_program;
    MeshUniforms plain = begin_program(mesh_program), textured;
    bool textured_ready = false;
    for (const DrawItem& item : items) {
      if (id_in_alpha && item.instance_id > 255) {
        Fail(ErrorKind::kResource, "renderer",
             "instance id " + std::to_string(item.instance_id) +
                 " above 255 (ids are 8-bit per view)");
      }
      if (item.mesh < 0 || item.mesh >= static_cast<int>(meshes.size())) {
        Fail(ErrorKind::kInvalid, "renderer",
             "draw item names unknown mesh handle " + std::to_string(item.mesh));
      }
      const GpuMesh& mesh = meshes[item.mesh];
      const GLuint program = mesh.texture != 0 ? textured_program : mesh_program;
      if (program != current_program) {
        if (program == textured_program && !textured_ready) {
          textured = begin_program(textured_program);
          textured_ready = true;
        } else {
          glUseProgram(program);
        }
        current_program = program;
      }
      const MeshUniforms& u = program == textured_program ? textured : plain;
      glUniformMatrix4fv(u.model, 1, GL_FALSE, item.model.data());
      const Eigen::Matrix3f normal_matrix = item.model.topLeftCorner<3, 3>().inverse().transpose();
      glUniformMatrix3fv(u.normal_matrix, 1, GL_FALSE, normal_matrix.data());
      glUniform1ui(u.instance_id, item.instance_id);
      if (mesh.texture != 0) {
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, mesh.texture);
      } else {
        glUniform3fv(u.colour, 1, item.colour.data());
        glUniform1i(u.pattern, static_cast<int>(item.pattern));
        glUniform1f(u.pattern_scale, item.pattern_scale);
      }
      glBindVertexArray(mesh.vao);
      glDrawElements(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, nullptr);
    }
    if (!lines.empty()) {
      glUseProgram(line_program);
      glUniformMatrix4fv(glGetUniformLocation(line_program, "u_view"), 1, GL_FALSE, view.data());
      glUniformMatrix4fv(glGetUniformLocation(line_program, "u_projection"), 1, GL_FALSE,
                         projection.data());
      glBindVertexArray(line_vao);
      glBindBuffer(GL_ARRAY_BUFFER, line_vbo);
      for (const LineBatch& batch : lines) {
        if (batch.points.size() < 2) continue;
        glUniform3fv(glGetUniformLocation(line_program, "u_colour"), 1, batch.colour.data());
        glUniform1i(glGetUniformLocation(line_program, "u_id_in_alpha"), id_in_alpha ? 1 : 0);
        glBufferData(GL_ARRAY_BUFFER, batch.points.size() * sizeof(Eigen::Vector3f),
                     batch.points.data(), GL_STREAM_DRAW);
        glDrawArrays(GL_LINES, 0, static_cast<GLsizei>(batch.points.size() / 2 * 2));
      }
    }
    glBindVertexArray(0);
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {
  impl_->mesh_program = LinkProgram(kMeshVertexShader, kMeshFragmentShader, "mesh");
  impl_->textured_program =
      LinkProgram(kTexturedVertexShader, kTexturedFragmentShader, "textured mesh");
  impl_->line_program = LinkProgram(kLineVertexShader, kLineFragmentShader, "line");
  glGenVertexArrays(1, &impl_->line_vao);
  glGenBuffers(1, &impl_->line_vbo);
  glBindVertexArray(impl_->line_vao);
  glBindBuffer(GL_ARRAY_BUFFER, impl_->line_vbo);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Eigen::Vector3f), nullptr);
  glBindVertexArray(0);
}

Renderer::~Renderer() {
  for (GpuMesh& mesh : impl_->meshes) {
    glDeleteVertexArrays(1, &mesh.vao);
    glDeleteBuffers(1, &mesh.vbo);
    glDeleteBuffers(1, &mesh.ebo);
    if (mesh.texture != 0) glDeleteTextures(1, &mesh.texture);
  }
  impl_->ReleaseTarget();
  glDeleteVertexArrays(1, &impl_->line_vao);
  glDeleteBuffers(1, &impl_->line_vbo);
  glDeleteProgram(impl_->mesh_program);
  glDeleteProgram(impl_->textured_program);
  glDeleteProgram(impl_->line_program);
}

int Renderer::UploadMesh(const TriangleMesh& mesh, const std::string& name) {
  mesh.Validate(name);
  // Interleave position + normal (+ texture coordinate).
  const bool textured = mesh.textured();
  const size_t stride = textured ? 8 : 6;
  std::vector<float> vertices;
  vertices.reserve(mesh.positions.size() * stride);
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    vertices.insert(vertices.end(),
                    {mesh.positions[i].x(), mesh.positions[i].y(), mesh.positions[i].z(),
                     mesh.normals[i].x(), mesh.normals[i].y(), mesh.normals[i].z()});
    if (textured) vertices.insert(vertices.end(), {mesh.texcoords[i].x(), mesh.texcoords[i].y()});
  }
  GpuMesh gpu;
  gpu.index_count = static_cast<GLsizei>(mesh.indices.size());
  glGenVertexArrays(1, &gpu.vao);
  glGenBuffers(1, &gpu.vbo);
  glGenBuffers(1, &gpu.ebo);
  glBindVertexArray(gpu.vao);
  glBindBuffer(GL_ARRAY_BUFFER, gpu.vbo);
  glBufferData(GL_ARRAY_BUFFER, vertices.size() * sizeof(float), vertices.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu.ebo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, mesh.indices.size() * sizeof(uint32_t), mesh.indices.data(),
               GL_STATIC_DRAW);
  const GLsizei stride_bytes = static_cast<GLsizei>(stride * sizeof(float));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride_bytes, nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride_bytes,
                        reinterpret_cast<void*>(3 * sizeof(float)));
  if (textured) {
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride_bytes,
                          reinterpret_cast<void*>(6 * sizeof(float)));
  }
  glBindVertexArray(0);
  if (textured) gpu.texture = UploadTexture(*mesh.texture);
  impl_->meshes.push_back(gpu);
  return static_cast<int>(impl_->meshes.size()) - 1;
}

RenderImages Renderer::Render(const std::vector<DrawItem>& items, const RenderRequest& request,
                              const std::vector<LineBatch>& lines) {
  impl_->Draw(items, lines, request, /*id_in_alpha=*/true);
  const int w = request.intrinsics.width, h = request.intrinsics.height;
  RenderImages out;
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  // GL rows start at the bottom; images start at the top: read, then flip.
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  if (request.read_depth) {
    impl_->depth_scratch.resize(static_cast<size_t>(w) * h);
    glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, impl_->depth_scratch.data());
    out.depth.create(h, w, CV_32FC1);
    const double n = request.near_m, f = request.far_m;
    const float* scratch = impl_->depth_scratch.data();
    // Rows are independent: linearise them on every core (llvmpipe is idle while we read back).
    cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
      for (int row = rows.start; row < rows.end; ++row) {
        const float* src = scratch + static_cast<size_t>(h - 1 - row) * w;
        float* dst = out.depth.ptr<float>(row);
        for (int col = 0; col < w; ++col) {
          const double d = src[col];
          dst[col] = d >= 1.0 ? 0.0f : static_cast<float>(LinearizeDepth(d, n, f));
        }
      }
    });
  }
  // One RGBA8 read (the format Mesa copies without conversion) gives colour and ids; one pass
  // splits them and flips the rows.
  if (request.read_rgb || request.read_ids) {
    impl_->rgba_scratch.create(h, w, CV_8UC4);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, impl_->rgba_scratch.data);
    if (request.read_rgb) out.rgb.create(h, w, CV_8UC3);
    if (request.read_ids) out.instance_ids.create(h, w, CV_32SC1);
    const cv::Mat& rgba = impl_->rgba_scratch;
    cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
      for (int row = rows.start; row < rows.end; ++row) {
        const uint8_t* src = rgba.ptr<uint8_t>(h - 1 - row);
        if (request.read_rgb) {
          uint8_t* dst = out.rgb.ptr<uint8_t>(row);
          for (int col = 0; col < w; ++col) {
            dst[3 * col] = src[4 * col];
            dst[3 * col + 1] = src[4 * col + 1];
            dst[3 * col + 2] = src[4 * col + 2];
          }
        }
        if (request.read_ids) {
          int32_t* ids = out.instance_ids.ptr<int32_t>(row);
          for (int col = 0; col < w; ++col) ids[col] = src[4 * col + 3];
        }
      }
    });
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return out;
}

unsigned Renderer::RenderToTexture(const std::vector<DrawItem>& items,
                                   const std::vector<LineBatch>& lines,
                                   const RenderRequest& request) {
  impl_->Draw(items, lines, request, /*id_in_alpha=*/false);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return impl_->colour_texture;
}

}  // namespace eta::sim
