#include "ui/panels/camera_panel.hpp"

#include <imgui.h>

#include <cmath>

namespace eta::ui {
namespace {

void ShowImage(const GlTexture& texture, const cv::Mat& depth, float width) {
  if (texture.empty()) {
    ImGui::TextDisabled("no view captured yet");
    return;
  }
  const float scale = width / static_cast<float>(texture.width());
  const ImVec2 size(width, texture.height() * scale);
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(texture.id())), size);
  if (ImGui::IsItemHovered() && !depth.empty()) {
    const ImVec2 mouse = ImGui::GetIO().MousePos;
    const int col = static_cast<int>((mouse.x - origin.x) / scale);
    const int row = static_cast<int>((mouse.y - origin.y) / scale);
    if (row >= 0 && row < depth.rows && col >= 0 && col < depth.cols) {
      const float z = depth.at<float>(row, col);
      ImGui::SetTooltip("pixel (%d, %d)  depth %s", col, row,
                        z > 0 && std::isfinite(z) ? (std::to_string(z).substr(0, 5) + " m").c_str()
                                                  : "none");
    }
  }
}

}  // namespace

void CameraPanel::Draw(const WorkbenchSnapshot& snapshot, float width) {
  if (snapshot.version != uploaded_version_) {
    rgb_.Upload(snapshot.rgb);
    depth_.Upload(snapshot.depth_rgb);
    mask_.Upload(snapshot.mask_rgb);
    uploaded_version_ = snapshot.version;
  }
  if (snapshot.current_view >= 0) {
    ImGui::Text("camera at t%d (observation o%d)", snapshot.current_view + 1,
                snapshot.viewpoints[snapshot.current_view].group + 1);
  }
  ImGui::TextUnformatted("RGB");
  ShowImage(rgb_, snapshot.depth, width);
  ImGui::TextUnformatted("Depth");
  ShowImage(depth_, snapshot.depth, width);
  ImGui::TextUnformatted("Mask");
  ShowImage(mask_, snapshot.depth, width);
}

}  // namespace eta::ui
