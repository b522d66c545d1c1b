#pragma once
// An RGB image uploaded as an OpenGL texture for ImGui::Image. Owns the texture; must be destroyed
// with the UI's context current.
#include <opencv2/core.hpp>

namespace eta::ui {

class GlTexture {
 public:
  GlTexture() = default;
  ~GlTexture();
  GlTexture(const GlTexture&) = delete;
  GlTexture& operator=(const GlTexture&) = delete;

  // CV_8UC3 RGB; re-uploads into the same texture when the size is unchanged.
  void Upload(const cv::Mat& rgb);
  unsigned id() const { return texture_; }
  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return texture_ == 0; }

 private:
  unsigned texture_ = 0;
  int width_ = 0, height_ = 0;
};

}  // namespace eta::ui

#include <imgui.h>

namespace eta::ui {

// ImGui::Image drawn without blending (camera pictures and the 3D view are opaque): under Mesa's
// software rasteriser every blended pixel also costs a framebuffer read.
void OpaqueImage(unsigned texture, const ImVec2& size, const ImVec2& uv0 = ImVec2(0, 0),
                 const ImVec2& uv1 = ImVec2(1, 1));

}  // namespace eta::ui
