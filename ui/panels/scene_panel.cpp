#include "ui/panels/scene_panel.hpp"

#include <imgui.h>

#include <algorithm>

#include "sim/scenario/overview.hpp"

namespace eta::ui {

void ScenePanel::Draw(const WorkbenchSnapshot& snapshot, float width, float height) {
  const int w = std::max(64, static_cast<int>(width));
  const int h = std::max(64, static_cast<int>(height));
  if (!renderer_) renderer_ = std::make_unique<sim::SceneRenderer>();
  sim::RenderRequest request;
  request.intrinsics = {w, h, 0.9 * h, 0.9 * h, w / 2.0, h / 2.0};
  request.pose = camera_.Pose();
  request.far_m = 10.0;
  request.light.background = {0.12f, 0.13f, 0.16f};
  const auto lines = sim::ViewpointFrusta(snapshot.viewpoints, snapshot.intrinsics, snapshot.current_view);
  const unsigned texture = renderer_->RenderToTexture(snapshot.drawables, lines, request);
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  // GL textures start at the bottom row: flip the v coordinates.
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(texture)),
               ImVec2(static_cast<float>(w), static_cast<float>(h)), ImVec2(0, 1), ImVec2(1, 0));
  if (ImGui::IsItemHovered()) {
    const ImGuiIO& io = ImGui::GetIO();
    if (io.MouseWheel != 0.0f) camera_.Zoom(io.MouseWheel);
    const bool pan = ImGui::IsMouseDragging(ImGuiMouseButton_Right) ||
                     (ImGui::IsMouseDragging(ImGuiMouseButton_Left) && io.KeyShift);
    if (pan) {
      camera_.Pan(io.MouseDelta.x, io.MouseDelta.y, static_cast<float>(h));
    } else if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {
      camera_.Orbit(io.MouseDelta.x, io.MouseDelta.y);
    }
    if (ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left) && !snapshot.viewpoints.empty()) {
      camera_.Focus(snapshot.viewpoints.front().target);
    }
  }
  ImGui::GetWindowDrawList()->AddText(ImVec2(origin.x + 8, origin.y + 6),
                                      IM_COL32(220, 220, 220, 255),
                                      "orbit: left drag   pan: right drag   zoom: scroll   "
                                      "focus object: double-click");
}

}  // namespace eta::ui
