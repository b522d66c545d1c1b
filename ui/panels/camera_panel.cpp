#include "ui/panels/camera_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace eta::ui {
namespace {

// Magenta: no candidate, hull or annotator colour uses it.
constexpr ImU32 kTruthColour = IM_COL32(255, 60, 230, 235);

ImU32 CandidateColour(const CandidateRecord& c, bool best) {
  if (best) return IM_COL32(255, 220, 40, 255);
  return c.kept ? IM_COL32(60, 220, 90, 255) : IM_COL32(235, 70, 60, 210);
}

void CandidateTooltip(const CandidateRecord& c, const GraspMatch* match) {
  const auto line = [](const char* name, const Criterion& k) {
    ImGui::Text("%-10s %-7s %s", name, ToString(k.verdict), k.detail.c_str());
  };
  ImGui::BeginTooltip();
  ImGui::Text("candidate %d  q = %.3f  width %.1f px  angle %.1f deg", c.index, c.grasp.quality,
              c.grasp.width, c.grasp.angle * 57.29578);
  line("depth", c.depth);
  line("width", c.width);
  line("reachable", c.reachable);
  line("centre", c.centre_on_mask);
  line("corners", c.corners_off_hull);
  if (c.score.valid) {
    ImGui::Text("lambda1/|q-m| = %.3f   lambda2/|w| = %.3f   S = %.3f", c.score.centre_term,
                c.score.width_term, c.score.score);
  } else {
    ImGui::Text("no score: %s", c.score.reason.c_str());
  }
  ImGui::Text("%s", c.kept ? "kept" : ("dropped: " + c.drop_reason).c_str());
  if (match != nullptr) {
    ImGui::Text("ground truth: %s (IoU %.2f)", match->correct ? "correct" : "wrong",
                match->best_iou);
  }
  ImGui::EndTooltip();
}

// Rectangles coloured by pass/fail with their score, the hull and its centroid; hovering a
// candidate shows every criterion, both score terms and S.
void DrawOverlay(const ViewDecision& decision, const ImagePlacement& at_image, int highlighted,
                 const AnnotationMetric* metric, bool hovered_image) {
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const auto at = [&](double x, double y) {
    return ImVec2(at_image.x + static_cast<float>(x + 0.5) * at_image.scale,
                  at_image.y + static_cast<float>(y + 0.5) * at_image.scale);
  };
  if (!decision.hull.empty()) {
    std::vector<ImVec2> hull;
    for (const auto& p : decision.hull.polygon) hull.push_back(at(p.x, p.y));
    draw->AddPolyline(hull.data(), static_cast<int>(hull.size()), IM_COL32(80, 200, 255, 230),
                      ImDrawFlags_Closed, 1.5f);
    const ImVec2 m = at(decision.hull.centroid.x(), decision.hull.centroid.y());
    draw->AddLine(ImVec2(m.x - 6, m.y), ImVec2(m.x + 6, m.y), IM_COL32(80, 200, 255, 255), 2.0f);
    draw->AddLine(ImVec2(m.x, m.y - 6), ImVec2(m.x, m.y + 6), IM_COL32(80, 200, 255, 255), 2.0f);
  }
  int hovered = -1;
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  double nearest = 14.0;
  for (size_t i = 0; i < decision.candidates.size(); ++i) {
    const CandidateRecord& c = decision.candidates[i];
    const bool best = static_cast<int>(i) == decision.best;
    ImVec2 corners[4];
    for (int k = 0; k < 4; ++k) {
      corners[k] = at(c.rectangle.corners[k].x(), c.rectangle.corners[k].y());
    }
    const bool thick = best || static_cast<int>(i) == highlighted;
    draw->AddPolyline(corners, 4, CandidateColour(c, best), ImDrawFlags_Closed,
                      thick ? 2.5f : 1.3f);
    // The jaw edges (where the fingers sit) in a darker line, so the closing axis reads.
    draw->AddLine(corners[1], corners[2], IM_COL32(20, 20, 20, 200), thick ? 2.5f : 1.5f);
    draw->AddLine(corners[3], corners[0], IM_COL32(20, 20, 20, 200), thick ? 2.5f : 1.5f);
    const ImVec2 centre = at(c.grasp.x, c.grasp.y);
    char label[32];
    if (c.score.valid) {
      std::snprintf(label, sizeof(label), "%d:%.2f", c.index, c.score.score);
    } else {
      std::snprintf(label, sizeof(label), "%d:-", c.index);
    }
    draw->AddText(ImVec2(centre.x + 3, centre.y - 14), CandidateColour(c, best), label);
    const double d = std::hypot(mouse.x - centre.x, mouse.y - centre.y);
    if (d < nearest) {
      nearest = d;
      hovered = static_cast<int>(i);
    }
  }
  if (hovered >= 0 && hovered_image) {
    const GraspMatch* match =
        metric != nullptr && hovered < static_cast<int>(metric->candidate_match.size())
            ? &metric->candidate_match[static_cast<size_t>(hovered)]
            : nullptr;
    CandidateTooltip(decision.candidates[static_cast<size_t>(hovered)], match);
  }
}

// The ground-truth rectangles over the image, jaw edges darker as for the candidates.
void DrawTruth(const std::vector<GraspRectangle>& truth, const ImagePlacement& at_image) {
  ImDrawList* draw = ImGui::GetWindowDrawList();
  for (const GraspRectangle& r : truth) {
    ImVec2 corners[4];
    for (int k = 0; k < 4; ++k) {
      corners[k] = ImVec2(at_image.x + static_cast<float>(r.corners[k].x() + 0.5) * at_image.scale,
                          at_image.y + static_cast<float>(r.corners[k].y() + 0.5) * at_image.scale);
    }
    draw->AddPolyline(corners, 4, kTruthColour, ImDrawFlags_Closed, 1.6f);
    draw->AddLine(corners[1], corners[2], IM_COL32(90, 0, 80, 230), 2.0f);
    draw->AddLine(corners[3], corners[0], IM_COL32(90, 0, 80, 230), 2.0f);
  }
}

// Where the decided grasp's fingertips will come down (orange), so a grasp that would land a
// finger on the object shows before it is executed.
void DrawFootprint(const std::vector<std::array<Eigen::Vector2d, 4>>& footprint,
                   const ImagePlacement& at_image) {
  ImDrawList* draw = ImGui::GetWindowDrawList();
  for (const auto& quad : footprint) {
    ImVec2 corners[4];
    for (int k = 0; k < 4; ++k) {
      corners[k] = ImVec2(at_image.x + static_cast<float>(quad[k].x() + 0.5) * at_image.scale,
                          at_image.y + static_cast<float>(quad[k].y() + 0.5) * at_image.scale);
    }
    draw->AddConvexPolyFilled(corners, 4, IM_COL32(255, 150, 30, 70));
    draw->AddPolyline(corners, 4, IM_COL32(255, 150, 30, 240), ImDrawFlags_Closed, 1.8f);
  }
}

// The truth toggle's line: the checkbox and what it would draw (or why nothing).
void TruthToggle(const DisplayedView& view, bool* show) {
  ImGui::Checkbox("ground truth [T]", show);
  ImGui::SameLine();
  if (view.has_truth) {
    ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(kTruthColour), "truth: %zu rectangles",
                       view.truth.size());
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip(
          "the object's ground truth (evaluation only, computed at setup) projected into this\n"
          "view; a top-1 is correct when it matches one (angle < 30 deg, Jaccard > 0.25)");
    }
  } else {
    ImGui::TextDisabled(
        "%s", view.truth_unavailable.empty() ? "no ground truth" : view.truth_unavailable.c_str());
  }
}

}  // namespace

ImagePlacement ShowTexture(const GlTexture& texture, float width) {
  ImagePlacement placement;
  if (texture.empty()) {
    ImGui::TextDisabled("no view captured yet");
    return placement;
  }
  placement.scale = width / static_cast<float>(texture.width());
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  placement.x = origin.x;
  placement.y = origin.y;
  placement.valid = true;
  OpaqueImage(texture.id(), ImVec2(width, texture.height() * placement.scale));
  return placement;
}

void CameraPanel::Upload(const DisplayedView& view) {
  if (view.key == uploaded_key_) return;
  rgb_.Upload(view.rgb);
  depth_.Upload(view.depth_rgb);
  mask_.Upload(view.mask_rgb);
  uploaded_key_ = view.key;
}

void CameraPanel::Draw(const DisplayedView& view, const AnnotationMetric* metric, float width,
                       float height) {
  Upload(view);
  ImGui::TextUnformatted(view.title.c_str());
  if (view.has_decision) {
    ImGui::SameLine();
    ImGui::TextDisabled("%s S %.2f (eps %.2f)", ToString(view.decision.action),
                        std::isfinite(view.decision.best_score) ? view.decision.best_score : 0.0,
                        view.decision.epsilon);
    ImGui::SameLine();
    ImGui::TextDisabled("(?)");
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip(
          "rectangles: green kept, red dropped, yellow best (label index:S);\n"
          "dark edges are the jaws; blue: the object's convex hull, + its centroid");
    }
  }
  TruthToggle(view, &show_truth_);
  const float image_width = std::min(width, (height * 0.45f) * 4.0f / 3.0f);
  const ImagePlacement rgb = ShowTexture(rgb_, image_width);
  const bool hovered_image = ImGui::IsItemHovered();
  if (rgb.valid && view.has_decision) {
    DrawOverlay(view.decision, rgb, highlighted_, metric, hovered_image);
  }
  // Over the candidates, so what is scored stays visible among 200 of them.
  if (rgb.valid && show_truth_ && view.has_truth) DrawTruth(view.truth, rgb);
  if (rgb.valid) DrawFootprint(view.gripper_footprint, rgb);
  // Depth and mask side by side; the depth under the cursor in a tooltip.
  const float small = (image_width - ImGui::GetStyle().ItemSpacing.x) / 2;
  const ImagePlacement depth = ShowTexture(depth_, small);
  if (depth.valid && ImGui::IsItemHovered() && !view.depth.empty()) {
    const ImVec2 mouse = ImGui::GetIO().MousePos;
    const int col = static_cast<int>((mouse.x - depth.x) / depth.scale);
    const int row = static_cast<int>((mouse.y - depth.y) / depth.scale);
    if (row >= 0 && row < view.depth.rows && col >= 0 && col < view.depth.cols) {
      const float z = view.depth.at<float>(row, col);
      if (z > 0 && std::isfinite(z)) {
        ImGui::SetTooltip("pixel (%d, %d)  depth %.3f m", col, row, z);
      } else {
        ImGui::SetTooltip("pixel (%d, %d)  no depth", col, row);
      }
    }
  }
  ImGui::SameLine();
  ShowTexture(mask_, small);

  highlighted_ = -1;
  if (!view.has_decision) return;
  const auto& candidates = view.decision.candidates;
  const bool with_truth = metric != nullptr && metric->candidate_match.size() == candidates.size();
  const int columns = with_truth ? 6 : 5;
  if (ImGui::BeginTable("candidates", columns,
                        ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY |
                            ImGuiTableFlags_Sortable | ImGuiTableFlags_SizingStretchProp,
                        ImVec2(0, std::max(80.0f, ImGui::GetContentRegionAvail().y)))) {
    ImGui::TableSetupScrollFreeze(0, 1);
    // The result gets most of the width: a width reason starts with the rule's name.
    ImGui::TableSetupColumn("#", ImGuiTableColumnFlags_DefaultSort, 0.35f);
    ImGui::TableSetupColumn("S", 0, 0.55f);
    ImGui::TableSetupColumn("q", 0, 0.5f);
    ImGui::TableSetupColumn("w px", 0, 0.6f);
    ImGui::TableSetupColumn("result", 0, 3.0f);
    if (with_truth) ImGui::TableSetupColumn("GT", 0, 0.6f);
    ImGui::TableHeadersRow();
    std::vector<int> rows(candidates.size());
    for (size_t i = 0; i < rows.size(); ++i) rows[i] = static_cast<int>(i);
    if (ImGuiTableSortSpecs* sort = ImGui::TableGetSortSpecs(); sort && sort->SpecsCount > 0) {
      const int column = sort->Specs[0].ColumnIndex;
      const bool ascending = sort->Specs[0].SortDirection == ImGuiSortDirection_Ascending;
      const auto key = [&](int i) -> double {
        const CandidateRecord& c = candidates[static_cast<size_t>(i)];
        switch (column) {
          case 1:
            return c.score.valid ? c.score.score : -1.0;
          case 2:
            return c.grasp.quality;
          case 3:
            return c.grasp.width;
          case 4:
            return c.kept ? 1.0 : 0.0;
          case 5:
            return with_truth ? metric->candidate_match[static_cast<size_t>(i)].best_iou : 0.0;
          default:
            return c.index;
        }
      };
      std::stable_sort(rows.begin(), rows.end(),
                       [&](int a, int b) { return ascending ? key(a) < key(b) : key(a) > key(b); });
    }
    for (int i : rows) {
      const CandidateRecord& c = candidates[static_cast<size_t>(i)];
      const bool best = i == view.decision.best;
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::PushStyleColor(ImGuiCol_Text,
                            ImGui::ColorConvertU32ToFloat4(CandidateColour(c, best)));
      ImGui::Text("%d", c.index);
      ImGui::PopStyleColor();
      const bool row_hovered = ImGui::IsItemHovered();
      ImGui::TableNextColumn();
      if (c.score.valid) {
        ImGui::Text("%.2f", c.score.score);
      } else {
        ImGui::TextDisabled("-");
      }
      ImGui::TableNextColumn();
      ImGui::Text("%.2f", c.grasp.quality);
      ImGui::TableNextColumn();
      ImGui::Text("%.0f", c.grasp.width);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(c.kept ? (best ? "kept, best" : "kept") : c.drop_reason.c_str());
      if (with_truth) {
        ImGui::TableNextColumn();
        const GraspMatch& m = metric->candidate_match[static_cast<size_t>(i)];
        ImGui::Text("%s %.2f", m.correct ? "ok" : "no", m.best_iou);
      }
      if (row_hovered || ImGui::IsItemHovered()) {
        highlighted_ = i;
        CandidateTooltip(c,
                         with_truth ? &metric->candidate_match[static_cast<size_t>(i)] : nullptr);
      }
    }
    ImGui::EndTable();
  }
}

}  // namespace eta::ui
