#include "ui/gl_texture.hpp"

#include <epoxy/gl.h>

#include "engine/core/error.hpp"

namespace eta::ui {

GlTexture::~GlTexture() {
  if (texture_ != 0) glDeleteTextures(1, &texture_);
}

void GlTexture::Upload(const cv::Mat& rgb) {
  if (rgb.empty()) return;
  if (rgb.type() != CV_8UC3) Fail(ErrorKind::kInvalid, "texture upload", "expects CV_8UC3 RGB");
  const cv::Mat continuous = rgb.isContinuous() ? rgb : rgb.clone();
  if (texture_ == 0) glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  if (continuous.cols == width_ && continuous.rows == height_) {
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, width_, height_, GL_RGB, GL_UNSIGNED_BYTE,
                    continuous.data);
  } else {
    width_ = continuous.cols;
    height_ = continuous.rows;
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, width_, height_, 0, GL_RGB, GL_UNSIGNED_BYTE,
                 continuous.data);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  }
  glBindTexture(GL_TEXTURE_2D, 0);
}

}  // namespace eta::ui

namespace eta::ui {
namespace {

void DisableBlend(const ImDrawList*, const ImDrawCmd*) { glDisable(GL_BLEND); }

}  // namespace

void OpaqueImage(unsigned texture, const ImVec2& size, const ImVec2& uv0, const ImVec2& uv1) {
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddCallback(DisableBlend, nullptr);
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(texture)), size, uv0, uv1);
  draw->AddCallback(ImDrawCallback_ResetRenderState, nullptr);  // the backend re-enables blending
}

}  // namespace eta::ui
