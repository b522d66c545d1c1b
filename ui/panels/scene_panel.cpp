#include "ui/panels/scene_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cstdio>

#include "sim/render/visualize.hpp"
#include "sim/scenario/overview.hpp"
#include "ui/gl_texture.hpp"

namespace eta::ui {
namespace {

enum class FrustumState { kPlanned, kCurrent, kVisited, kUnreachable };

FrustumState StateOf(const WorkbenchSnapshot& s, int view) {
  if (view == s.current_view) return FrustumState::kCurrent;
  if (std::find(s.visited.begin(), s.visited.end(), view) != s.visited.end()) {
    return FrustumState::kVisited;
  }
  if (view < static_cast<int>(s.reachable.size()) && !s.reachable[view]) {
    return FrustumState::kUnreachable;
  }
  return FrustumState::kPlanned;
}

Eigen::Vector3f StateColour(FrustumState state, int group) {
  const Eigen::Vector3f c = sim::ObservationGroupColour(group);
  switch (state) {
    case FrustumState::kCurrent:
      return {1.0f, 1.0f, 1.0f};
    case FrustumState::kVisited:
      return 0.35f * c + Eigen::Vector3f(0.12f, 0.12f, 0.12f);
    case FrustumState::kUnreachable:
      return {0.4f, 0.4f, 0.4f};
    case FrustumState::kPlanned:
      break;
  }
  return c;
}

ImU32 ToImColour(const Eigen::Vector3f& c) {
  return IM_COL32(static_cast<int>(c.x() * 255), static_cast<int>(c.y() * 255),
                  static_cast<int>(c.z() * 255), 255);
}

std::vector<sim::LineBatch> GraspLines(const WorldGrasp& g, const Eigen::Vector3f& colour) {
  sim::LineBatch b;
  b.colour = colour;
  const Eigen::Vector3f c = g.centre.cast<float>();
  const Eigen::Vector3f axis = g.closing_axis.normalized().cast<float>();
  const Eigen::Vector3f approach = g.approach.normalized().cast<float>();
  const float half = static_cast<float>(std::max(0.01, g.opening_m / 2.0));
  const Eigen::Vector3f left = c - half * axis, right = c + half * axis;
  const Eigen::Vector3f back = -0.05f * approach;
  b.points = {left,        right,                                 // closing axis
              left,        left + back,     right, right + back,  // the two fingers
              c + back,    c + back * 2.6f,                       // approach
              left + back, right + back};                         // the gripper's palm
  return {b};
}

// The gripper's fingers as wire boxes at a TCP pose: the ghost of what the robot will do.
sim::LineBatch GhostGripper(const Eigen::Isometry3d& tcp, double gap_m, const GraspMotion& motion,
                            const Eigen::Vector3f& colour) {
  sim::LineBatch b;
  b.colour = colour;
  const auto boxes = FingerBoxCorners(tcp, gap_m, motion);
  for (const auto& box : boxes) {
    // The 12 edges: corner pairs that differ in one bit.
    for (int i = 0; i < 8; ++i) {
      for (int bit : {1, 2, 4}) {
        if (i & bit) continue;
        b.points.push_back(box[i].cast<float>());
        b.points.push_back(box[i | bit].cast<float>());
      }
    }
  }
  // The palm bar joining the finger roots.
  b.points.push_back(boxes[0][0].cast<float>());
  b.points.push_back(boxes[1][1].cast<float>());
  return b;
}

}  // namespace

void ScenePanel::Draw(const WorkbenchSnapshot& snapshot, float width, float height) {
  const int w = std::max(64, static_cast<int>(width));
  const int h = std::max(64, static_cast<int>(height));
  if (!renderer_) renderer_ = std::make_unique<sim::SceneRenderer>();
  sim::RenderRequest request;
  request.intrinsics = {w, h, 0.9 * h, 0.9 * h, w / 2.0, h / 2.0};
  request.pose = camera_.Pose();
  request.far_m = 10.0;
  request.light.background = {0.12f, 0.13f, 0.16f};
  request.read_depth = request.read_ids = false;

  std::vector<sim::LineBatch> lines;
  for (const auto& v : snapshot.viewpoints) {
    const FrustumState state = StateOf(snapshot, v.index);
    lines.push_back(sim::FrustumLines(snapshot.intrinsics, v.pose,
                                      state == FrustumState::kCurrent ? 0.08 : 0.06,
                                      StateColour(state, v.group)));
  }
  if (snapshot.chosen_grasp) {
    const Eigen::Vector3f colour =
        !snapshot.summary.grasp_attempted ? Eigen::Vector3f(1.0f, 0.86f, 0.16f)
        : snapshot.summary.grasp_success  ? Eigen::Vector3f(0.3f, 1.0f, 0.4f)
                                          : Eigen::Vector3f(1.0f, 0.3f, 0.25f);
    for (auto& b : GraspLines(*snapshot.chosen_grasp, colour)) lines.push_back(std::move(b));
    // Before it is executed: the ghost gripper at the pre-grasp (dim) and grasp poses.
    if (snapshot.chosen_poses && !snapshot.summary.grasp_attempted) {
      lines.push_back(GhostGripper(snapshot.chosen_poses->pre_grasp, snapshot.chosen_gap_m,
                                   snapshot.grasp_motion, {0.55f, 0.45f, 0.2f}));
      lines.push_back(GhostGripper(snapshot.chosen_poses->grasp, snapshot.chosen_gap_m,
                                   snapshot.grasp_motion, {1.0f, 0.6f, 0.15f}));
    }
  }
  char key[160];
  const Eigen::Vector3d eye = request.pose.position();
  std::snprintf(key, sizeof(key), "%llu %d %d %.5f %.5f %.5f %.5f %.5f %.5f",
                static_cast<unsigned long long>(snapshot.version), w, h, eye.x(), eye.y(), eye.z(),
                camera_.target().x(), camera_.target().y(), camera_.target().z());
  if (texture_ == 0 || rendered_key_ != key) {
    texture_ = renderer_->RenderToTexture(snapshot.drawables, lines, request);
    rendered_key_ = key;
  }
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  // GL textures start at the bottom row: flip the v coordinates.
  OpaqueImage(texture_, ImVec2(static_cast<float>(w), static_cast<float>(h)), ImVec2(0, 1),
              ImVec2(1, 0));
  const bool hovered = ImGui::IsItemHovered();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  // Viewpoint labels at the camera centres, in the frustum's state colour.
  for (const auto& v : snapshot.viewpoints) {
    const auto pixel = ProjectWorld(request.intrinsics, request.pose, v.pose.position());
    if (!pixel) continue;
    const FrustumState state = StateOf(snapshot, v.index);
    char label[16];
    std::snprintf(label, sizeof(label), "t%d", v.index + 1);
    draw->AddText(ImVec2(origin.x + static_cast<float>(pixel->x()) + 4,
                         origin.y + static_cast<float>(pixel->y()) - 14),
                  ToImColour(StateColour(state, v.group)), label);
  }
  if (hovered) {
    const ImGuiIO& io = ImGui::GetIO();
    if (io.MouseWheel != 0.0f) camera_.Zoom(io.MouseWheel);
    const bool pan = ImGui::IsMouseDragging(ImGuiMouseButton_Right) ||
                     (ImGui::IsMouseDragging(ImGuiMouseButton_Left) && io.KeyShift);
    if (pan) {
      camera_.Pan(io.MouseDelta.x, io.MouseDelta.y, static_cast<float>(h));
    } else if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) {
      camera_.Orbit(io.MouseDelta.x, io.MouseDelta.y);
    }
    if (ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
      // Focus on the surface under the cursor: one depth render on demand (none: the object).
      sim::RenderRequest pick = request;
      pick.read_rgb = false;
      pick.read_depth = true;
      const sim::RenderImages images = renderer_->Render(snapshot.drawables, pick);
      const int col = static_cast<int>(io.MousePos.x - origin.x);
      const int row = static_cast<int>(io.MousePos.y - origin.y);
      float z = 0.0f;
      if (!images.depth.empty() && row >= 0 && row < images.depth.rows && col >= 0 &&
          col < images.depth.cols) {
        z = images.depth.at<float>(row, col);
      }
      if (z > 0.0f && z < pick.far_m * 0.99) {
        camera_.Focus(DeprojectWorld(request.intrinsics, request.pose, {col, row}, z));
      } else if (!snapshot.viewpoints.empty()) {
        camera_.Focus(snapshot.viewpoints.front().target);
      }
      rendered_key_.clear();
    }
  }
  draw->AddText(ImVec2(origin.x + 8, origin.y + 6), IM_COL32(220, 220, 220, 255),
                "left drag orbit   right/shift drag pan   scroll zoom   double-click focus");
  // Legend: colour = observation group, brightness = state.
  float y = origin.y + static_cast<float>(h) - 20;
  float x = origin.x + 8;
  const auto legend = [&](const char* text, ImU32 colour) {
    draw->AddText(ImVec2(x, y), colour, text);
    x += ImGui::CalcTextSize(text).x + 14;
  };
  int groups = 0;
  for (const auto& v : snapshot.viewpoints) groups = std::max(groups, v.group + 1);
  for (int g = 0; g < groups; ++g) {
    char label[16];
    std::snprintf(label, sizeof(label), "o%d", g + 1);
    legend(label, ToImColour(sim::ObservationGroupColour(g)));
  }
  legend("white current", IM_COL32(255, 255, 255, 255));
  legend("bright planned", IM_COL32(200, 200, 200, 255));
  legend("dim visited", IM_COL32(110, 110, 110, 255));
  if (snapshot.chosen_grasp) legend("chosen grasp", IM_COL32(255, 220, 40, 255));
  if (snapshot.chosen_poses && !snapshot.summary.grasp_attempted)
    legend("ghost gripper", IM_COL32(255, 150, 40, 255));
}

}  // namespace eta::ui
