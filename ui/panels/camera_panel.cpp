#include "ui/panels/camera_panel.hpp"

#include <imgui.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace eta::ui {
namespace {

ImU32 CandidateColour(const CandidateRecord& c, bool best) {
  if (best) return IM_COL32(255, 220, 40, 255);
  return c.kept ? IM_COL32(60, 220, 90, 255) : IM_COL32(235, 70, 60, 200);
}

// Rectangles coloured by pass/fail with their score, the hull and its centroid; hovering a
// candidate shows every criterion, both score terms and S.
void DrawOverlay(const ViewDecision& decision, ImVec2 origin, float scale) {
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const auto at = [&](double x, double y) {
    return ImVec2(origin.x + static_cast<float>(x + 0.5) * scale, origin.y + static_cast<float>(y + 0.5) * scale);
  };
  if (!decision.hull.empty()) {
    std::vector<ImVec2> hull;
    for (const auto& p : decision.hull.polygon) hull.push_back(at(p.x, p.y));
    draw->AddPolyline(hull.data(), static_cast<int>(hull.size()), IM_COL32(80, 200, 255, 220), true, 1.5f);
    const ImVec2 m = at(decision.hull.centroid.x(), decision.hull.centroid.y());
    draw->AddLine(ImVec2(m.x - 5, m.y), ImVec2(m.x + 5, m.y), IM_COL32(80, 200, 255, 255), 2.0f);
    draw->AddLine(ImVec2(m.x, m.y - 5), ImVec2(m.x, m.y + 5), IM_COL32(80, 200, 255, 255), 2.0f);
  }
  const CandidateRecord* hovered = nullptr;
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  double nearest = 14.0;
  for (size_t i = 0; i < decision.candidates.size(); ++i) {
    const CandidateRecord& c = decision.candidates[i];
    const bool best = static_cast<int>(i) == decision.best;
    ImVec2 corners[4];
    for (int k = 0; k < 4; ++k) corners[k] = at(c.rectangle.corners[k].x(), c.rectangle.corners[k].y());
    draw->AddPolyline(corners, 4, CandidateColour(c, best), true, best ? 2.5f : 1.5f);
    const ImVec2 centre = at(c.grasp.x, c.grasp.y);
    char label[32];
    std::snprintf(label, sizeof(label), "%d:%s", c.index,
                  c.score.valid ? std::to_string(c.score.score).substr(0, 4).c_str() : "-");
    draw->AddText(ImVec2(centre.x + 3, centre.y - 14), CandidateColour(c, best), label);
    const double d = std::hypot(mouse.x - centre.x, mouse.y - centre.y);
    if (d < nearest) {
      nearest = d;
      hovered = &c;
    }
  }
  if (hovered != nullptr && ImGui::IsItemHovered()) {
    const auto line = [](const char* name, const Criterion& c) {
      ImGui::Text("%-10s %-7s %s", name, ToString(c.verdict), c.detail.c_str());
    };
    ImGui::BeginTooltip();
    ImGui::Text("candidate %d  q = %.3f  width %.1f px  angle %.1f deg", hovered->index,
                hovered->grasp.quality, hovered->grasp.width, hovered->grasp.angle * 57.29578);
    line("depth", hovered->depth);
    line("width", hovered->width);
    line("reachable", hovered->reachable);
    line("centre", hovered->centre_on_mask);
    line("corners", hovered->corners_off_hull);
    if (hovered->score.valid) {
      ImGui::Text("lambda1/|q-m| = %.3f   lambda2/|w| = %.3f   S = %.3f", hovered->score.centre_term,
                  hovered->score.width_term, hovered->score.score);
    } else {
      ImGui::Text("no score: %s", hovered->score.reason.c_str());
    }
    ImGui::Text("%s", hovered->kept ? "kept" : ("dropped: " + hovered->drop_reason).c_str());
    ImGui::EndTooltip();
  }
}

void ShowImage(const GlTexture& texture, const cv::Mat& depth, float width,
               const ViewDecision* overlay = nullptr) {
  if (texture.empty()) {
    ImGui::TextDisabled("no view captured yet");
    return;
  }
  const float scale = width / static_cast<float>(texture.width());
  const ImVec2 size(width, texture.height() * scale);
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(texture.id())), size);
  if (overlay != nullptr) {
    DrawOverlay(*overlay, origin, scale);
    return;
  }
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
  ImGui::TextUnformatted(snapshot.has_decision ? "RGB + candidates (green kept, red dropped, yellow best), hull"
                                               : "RGB");
  ShowImage(rgb_, snapshot.depth, width, snapshot.has_decision ? &snapshot.decision : nullptr);
  ImGui::TextUnformatted("Depth");
  ShowImage(depth_, snapshot.depth, width);
  ImGui::TextUnformatted("Mask");
  ShowImage(mask_, snapshot.depth, width);
}

}  // namespace eta::ui
