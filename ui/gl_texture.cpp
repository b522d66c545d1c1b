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
