#include "ui/panels/plots_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace eta::ui {

void PlotsPanel::Draw(const WorkbenchSnapshot& snapshot, float width, float height) {
  const float plot_height = std::max(60.0f, height - 3 * ImGui::GetTextLineHeightWithSpacing());
  const float column = (width - 2 * ImGui::GetStyle().ItemSpacing.x) / 3;

  // Best S per view step, with the epsilon threshold as a dashed line.
  ImGui::BeginGroup();
  const double epsilon = snapshot.settings.assess.quality.epsilon;
  std::vector<float> scores;
  float top = static_cast<float>(epsilon) * 1.5f;
  for (const StepScore& s : snapshot.step_scores) {
    const float v = std::isfinite(s.best_score) ? static_cast<float>(s.best_score) : 0.0f;
    scores.push_back(v);
    top = std::max(top, v * 1.1f);
  }
  ImGui::Text("best S per step, eps %.2f", epsilon);
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const ImVec2 size(column, plot_height);
  if (scores.size() == 1) scores.push_back(scores.front());  // PlotLines needs two points
  ImGui::PlotLines("##S", scores.data(), static_cast<int>(scores.size()), 0,
                   scores.empty() ? "no view step yet" : nullptr, 0.0f, top, size);
  const ImGuiStyle& style = ImGui::GetStyle();
  const float inner_top = origin.y + style.FramePadding.y;
  const float inner_height = size.y - 2 * style.FramePadding.y;
  const float y_eps = inner_top + inner_height * (1.0f - static_cast<float>(epsilon) / top);
  ImDrawList* draw = ImGui::GetWindowDrawList();
  for (float x = origin.x + style.FramePadding.x; x < origin.x + size.x - 8; x += 10) {
    draw->AddLine(ImVec2(x, y_eps), ImVec2(x + 5, y_eps), IM_COL32(255, 220, 40, 200), 1.0f);
  }
  if (!snapshot.step_scores.empty()) {
    std::string views;
    for (const StepScore& s : snapshot.step_scores) {
      views += 't';
      views += std::to_string(s.viewpoint + 1);
      views += s.grasp ? "* " : " ";
    }
    ImGui::TextDisabled("%s", views.c_str());
  }
  ImGui::EndGroup();

  // EE per object and the cumulative success rate over the object sequence.
  std::vector<float> ee, success;
  int successes = 0;
  for (size_t i = 0; i < snapshot.objects.size(); ++i) {
    ee.push_back(static_cast<float>(snapshot.objects[i].ee));
    successes += snapshot.objects[i].grasp_success ? 1 : 0;
    success.push_back(static_cast<float>(successes) / static_cast<float>(i + 1));
  }
  ImGui::SameLine();
  ImGui::BeginGroup();
  double mean_ee = 0.0;
  for (float v : ee) mean_ee += v;
  if (!ee.empty()) mean_ee /= static_cast<double>(ee.size());
  ImGui::Text("EE per object, mean %.2f", mean_ee);
  ImGui::PlotHistogram("##EE", ee.data(), static_cast<int>(ee.size()), 0,
                       ee.empty() ? "no object finished" : nullptr, 0.0f, 1.0f, size);
  if (ImGui::IsItemHovered() && !snapshot.objects.empty()) {
    ImGui::BeginTooltip();
    for (const ObjectResult& o : snapshot.objects) {
      ImGui::Text("%-16s SG %2d  EE %.3f  %s", o.object.c_str(), o.views_visited, o.ee,
                  o.grasp_success ? "grasped" : (o.decided_grasp ? "grasp failed" : "no grasp"));
    }
    ImGui::EndTooltip();
  }
  ImGui::EndGroup();
  ImGui::SameLine();
  ImGui::BeginGroup();
  ImGui::Text("grasped %d of %zu", successes, snapshot.objects.size());
  if (success.size() == 1) success.push_back(success.front());
  ImGui::PlotLines("##success", success.data(), static_cast<int>(success.size()), 0,
                   success.empty() ? "no object finished" : nullptr, 0.0f, 1.0f, size);
  ImGui::EndGroup();
}

}  // namespace eta::ui
