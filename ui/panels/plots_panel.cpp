#include "ui/panels/plots_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/knowledge/knowledge_pool.hpp"

namespace eta::ui {
namespace {

struct Series {
  std::vector<float> values;  // NaN: a gap
  ImU32 colour;
  const char* label;
};

// A framed line chart on the window's draw list: several series over a shared y range, an
// optional dashed threshold, points marked so a one-value series is still visible.
void DrawLineChart(const char* id, const std::vector<Series>& series, float lo, float hi,
                   ImVec2 size, const char* empty_text, float threshold = NAN) {
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton(id, size);
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImGuiStyle& style = ImGui::GetStyle();
  draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y),
                      ImGui::GetColorU32(ImGuiCol_FrameBg), style.FrameRounding);
  const float pad = style.FramePadding.x;
  const float x0 = origin.x + pad, x1 = origin.x + size.x - pad;
  const float y0 = origin.y + pad, y1 = origin.y + size.y - pad;
  const auto y_of = [&](float v) { return y1 - (y1 - y0) * (v - lo) / std::max(1e-9f, hi - lo); };
  if (std::isfinite(threshold)) {
    const float y = y_of(threshold);
    for (float x = x0; x < x1 - 5; x += 10)
      draw->AddLine(ImVec2(x, y), ImVec2(x + 5, y), IM_COL32(255, 220, 40, 200), 1.0f);
  }
  size_t longest = 0;
  for (const Series& s : series) longest = std::max(longest, s.values.size());
  if (longest == 0) {
    const ImVec2 text = ImGui::CalcTextSize(empty_text);
    draw->AddText(ImVec2(origin.x + (size.x - text.x) / 2, origin.y + (size.y - text.y) / 2),
                  ImGui::GetColorU32(ImGuiCol_TextDisabled), empty_text);
    return;
  }
  const float dx = longest > 1 ? (x1 - x0) / static_cast<float>(longest - 1) : 0.0f;
  for (const Series& s : series) {
    for (size_t i = 0; i < s.values.size(); ++i) {
      if (!std::isfinite(s.values[i])) continue;
      const ImVec2 p(longest > 1 ? x0 + dx * i : (x0 + x1) / 2,
                     y_of(std::clamp(s.values[i], lo, hi)));
      draw->AddCircleFilled(p, 2.5f, s.colour);
      if (i > 0 && std::isfinite(s.values[i - 1])) {
        const ImVec2 q(x0 + dx * (i - 1), y_of(std::clamp(s.values[i - 1], lo, hi)));
        draw->AddLine(q, p, s.colour, 1.5f);
      }
    }
  }
  // Legend, top left.
  float x = x0 + 2;
  for (const Series& s : series) {
    if (s.label == nullptr) continue;
    draw->AddRectFilled(ImVec2(x, y0 + 4), ImVec2(x + 8, y0 + 12), s.colour);
    draw->AddText(ImVec2(x + 11, y0), ImGui::GetColorU32(ImGuiCol_Text), s.label);
    x += 16 + ImGui::CalcTextSize(s.label).x;
  }
}

constexpr ImU32 kBlue = IM_COL32(90, 160, 255, 255);
constexpr ImU32 kGreen = IM_COL32(90, 220, 120, 255);
constexpr ImU32 kOrange = IM_COL32(255, 150, 60, 255);
constexpr ImU32 kRed = IM_COL32(240, 90, 80, 255);

void RightWrong(bool correct) {
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(correct ? kGreen : kRed), "%s",
                     correct ? "right" : "wrong");
}

void Top1Line(const char* when, const ImageGrasp& g) {
  ImGui::Text("%s: (%.0f, %.0f) w %.0f px, %.0f deg, q %.2f", when, g.x, g.y, g.width,
              g.angle * 57.29578, g.quality);
}

// One row's cells: object, t1 top-1 before -> after, what changed, source split before -> after.
void AdaptationCells(const AdaptationRow& r) {
  const AdaptationEffect& e = r.effect;
  ImGui::TableNextColumn();
  ImGui::Text("%s%s", r.object.c_str(), r.current ? " *" : "");
  const bool hovered = ImGui::IsItemHovered();
  ImGui::TableNextColumn();
  ImGui::Text("%d", r.visit);
  ImGui::TableNextColumn();
  if (e.t1_scored) {
    RightWrong(e.correct_before);
    ImGui::SameLine(0, 4);
    ImGui::TextUnformatted("->");
    ImGui::SameLine(0, 4);
    if (e.scored_after) {
      RightWrong(e.correct_after);
    } else {
      ImGui::TextDisabled("-");
    }
  } else {
    ImGui::TextDisabled("no t1 truth");
  }
  ImGui::TableNextColumn();
  if (!r.note.empty()) {
    ImGui::TextDisabled("not adapted");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", r.note.c_str());
  } else if (!e.weights_changed) {
    ImGui::TextDisabled("rolled back");
  } else if (e.scored_after) {
    ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(e.moved ? kOrange : kBlue), "%s",
                       e.moved ? "moved" : "same");
  } else {
    ImGui::TextDisabled("adapted");
  }
  ImGui::TableNextColumn();
  if (std::isfinite(e.source_before) && std::isfinite(e.source_after)) {
    const double change = e.source_after - e.source_before;
    const ImU32 colour = change < -1e-9 ? kRed : (change > 1e-9 ? kGreen : kBlue);
    ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(colour), "%.2f -> %.2f", e.source_before,
                       e.source_after);
  } else {
    ImGui::TextDisabled("-");
  }
  if (hovered) {
    ImGui::BeginTooltip();
    ImGui::Text("%s%s: %d adaptation(s), %d truth rectangle(s) on t1", r.object.c_str(),
                r.current ? " (current object)" : "", e.adaptations, e.t1_truth_rectangles);
    if (e.t1_scored) Top1Line("top-1 before", e.top1_before);
    if (e.scored_after) Top1Line("top-1 after ", e.top1_after);
    if (!r.note.empty()) ImGui::Text("not adapted: %s", r.note.c_str());
    if (e.source_views > 0) ImGui::Text("source split: %d held-out views", e.source_views);
    ImGui::EndTooltip();
  }
}

// Per object: the t1 top-1 before / after its adaptation and the source split before / after.
void DrawAdaptationTable(const WorkbenchSnapshot& snapshot, float width, float height) {
  const std::vector<AdaptationRow> rows = AdaptationRows(snapshot);
  int scored = 0, right_before = 0, right_after = 0;
  // Per visit (first, second and later): t1 right after adapting / scored.
  int visit_scored[2] = {0, 0}, visit_right[2] = {0, 0};
  double first_source = NAN, last_source = NAN;
  for (const AdaptationRow& r : rows) {
    const AdaptationEffect& e = r.effect;
    if (e.t1_scored) {
      ++scored;
      right_before += e.correct_before ? 1 : 0;
      const bool right = e.scored_after ? e.correct_after : e.correct_before;
      right_after += right ? 1 : 0;
      const int v = r.visit > 1 ? 1 : 0;
      ++visit_scored[v];
      visit_right[v] += right ? 1 : 0;
    }
    if (!std::isfinite(first_source) && std::isfinite(e.source_before))
      first_source = e.source_before;
    if (std::isfinite(e.source_after)) last_source = e.source_after;
  }
  if (scored == 0) {
    ImGui::TextUnformatted("adaptation per object");
  } else if (std::isfinite(first_source) && std::isfinite(last_source)) {
    ImGui::Text("t1 right %d -> %d of %d, source %.2f -> %.2f", right_before, right_after, scored,
                first_source, last_source);
  } else {
    ImGui::Text("t1 top-1 right %d -> %d of %d", right_before, right_after, scored);
  }
  if (visit_scored[1] > 0) {
    ImGui::Text("first visits %d / %d, second visits %d / %d", visit_right[0], visit_scored[0],
                visit_right[1], visit_scored[1]);
  }
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip(
        "per object: GNet's top-1 on its t1 view (captured at setup) against the ground truth,\n"
        "when the object was set up and after its latest adaptation, whether it moved; and the\n"
        "top-1 accuracy on the held-out source split before and after (forgetting).\n%s",
        snapshot.source_status.c_str());
  }
  const ImGuiTableFlags flags = ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg |
                                ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingStretchProp;
  if (!ImGui::BeginTable("adaptation", 5, flags, ImVec2(width, height))) return;
  ImGui::TableSetupScrollFreeze(0, 1);
  ImGui::TableSetupColumn("object", 0, 1.3f);
  ImGui::TableSetupColumn("visit", 0, 0.4f);
  ImGui::TableSetupColumn("t1 top-1", 0, 1.5f);
  ImGui::TableSetupColumn("change", 0, 1.0f);
  ImGui::TableSetupColumn("source", 0, 1.3f);
  ImGui::TableHeadersRow();
  for (const AdaptationRow& r : rows) {
    ImGui::TableNextRow();
    AdaptationCells(r);
  }
  if (rows.empty()) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::TextDisabled("no object yet");
  }
  ImGui::EndTable();
}

}  // namespace

std::vector<AdaptationRow> AdaptationRows(const WorkbenchSnapshot& snapshot) {
  std::vector<AdaptationRow> rows;
  for (const FinishedObject& o : snapshot.objects) {
    AdaptationRow row;
    row.object = o.object;
    row.visit = o.visit;
    row.effect = o.effect;
    if (o.effect.adaptations == 0) {
      row.note = o.adaptations.empty()
                     ? "automatic adaptation off"
                     : (o.adaptations.back().note.empty() ? "no pseudo-labels"
                                                          : o.adaptations.back().note);
    }
    rows.push_back(row);
  }
  if (!snapshot.episode_done && snapshot.current_effect.adaptations > 0) {
    AdaptationRow row;
    row.object = snapshot.scenario.object;
    row.current = true;
    row.effect = snapshot.current_effect;
    rows.push_back(row);
  }
  return rows;
}

void PlotsPanel::Draw(const WorkbenchSnapshot& snapshot, float width, float height) {
  // Five plots and the adaptation table (two columns wide) side by side, each column at least
  // kMinColumn wide; a narrower panel scrolls sideways.
  constexpr int kColumns = 7;
  constexpr float kMinColumn = 200.0f;
  const float scrollbar = ImGui::GetStyle().ScrollbarSize;
  const float spacing = ImGui::GetStyle().ItemSpacing.x;
  const float fitted = (width - (kColumns - 1) * spacing) / static_cast<float>(kColumns);
  const float column = std::max(kMinColumn, fitted);
  const bool scrolls = fitted < kMinColumn;
  const float plot_height = std::max(
      60.0f, height - 3 * ImGui::GetTextLineHeightWithSpacing() - (scrolls ? scrollbar : 0.0f));
  const ImVec2 size(column, plot_height);
  ImGui::BeginChild("##plots", ImVec2(width, height), false, ImGuiWindowFlags_HorizontalScrollbar);

  // 1. Best S per view step, with the epsilon threshold.
  ImGui::BeginGroup();
  const double epsilon = snapshot.settings.assess.quality.epsilon;
  Series scores{{}, kBlue, nullptr};
  float top = static_cast<float>(epsilon) * 1.5f;
  for (const StepScore& s : snapshot.step_scores) {
    scores.values.push_back(std::isfinite(s.best_score) ? static_cast<float>(s.best_score) : 0.0f);
    top = std::max(top, scores.values.back() * 1.1f);
  }
  ImGui::Text("best S per step, eps %.2f", epsilon);
  DrawLineChart("##S", {scores}, 0.0f, top, size, "no view step yet", static_cast<float>(epsilon));
  if (!snapshot.step_scores.empty()) {
    std::string views;
    for (const StepScore& s : snapshot.step_scores) {
      views += 't' + std::to_string(s.viewpoint + 1) + (s.grasp ? "* " : " ");
    }
    ImGui::TextDisabled("%s", views.c_str());
  }
  ImGui::EndGroup();

  // 2. What each object's adaptation did: t1 top-1 and source split, before and after.
  ImGui::SameLine();
  ImGui::BeginGroup();
  DrawAdaptationTable(snapshot, std::max(360.0f, 1.8f * column), plot_height);
  ImGui::EndGroup();

  // 3. EE per object.
  std::vector<float> ee;
  for (const FinishedObject& o : snapshot.objects) ee.push_back(static_cast<float>(o.ee));
  double mean_ee = 0.0;
  for (float v : ee) mean_ee += v;
  if (!ee.empty()) mean_ee /= static_cast<double>(ee.size());
  ImGui::SameLine();
  ImGui::BeginGroup();
  ImGui::Text("EE per object, mean %.2f", mean_ee);
  ImGui::PlotHistogram("##EE", ee.data(), static_cast<int>(ee.size()), 0,
                       ee.empty() ? "no object finished" : nullptr, 0.0f, 1.0f, size);
  if (ImGui::IsItemHovered() && !snapshot.objects.empty()) {
    ImGui::BeginTooltip();
    for (const FinishedObject& o : snapshot.objects) {
      ImGui::Text(
          "%-16s SG %2d  EE %.3f  %s%s", o.object.c_str(), o.views_visited, o.ee,
          o.grasp_success ? "grasped" : (o.decided_grasp ? "grasp failed" : "no grasp"),
          o.evaluated ? (o.rect_correct ? ", rectangle correct" : ", rectangle wrong") : "");
    }
    ImGui::EndTooltip();
  }
  ImGui::EndGroup();

  // 4. Accuracy (rectangle metric; an object without a decided grasp counts as wrong) and
  // physical success over the sequence, cumulative.
  Series accuracy{{}, kGreen, "accuracy"}, success{{}, kBlue, "success"};
  int correct = 0, successes = 0;
  for (size_t i = 0; i < snapshot.objects.size(); ++i) {
    correct += snapshot.objects[i].rect_correct ? 1 : 0;
    successes += snapshot.objects[i].grasp_success ? 1 : 0;
    accuracy.values.push_back(static_cast<float>(correct) / static_cast<float>(i + 1));
    success.values.push_back(static_cast<float>(successes) / static_cast<float>(i + 1));
  }
  ImGui::SameLine();
  ImGui::BeginGroup();
  ImGui::Text("correct %d, grasped %d of %zu", correct, successes, snapshot.objects.size());
  DrawLineChart("##accuracy", {accuracy, success}, 0.0f, 1.0f, size, "no object finished");
  ImGui::EndGroup();

  // 5. Losses: L_act per step of the last adaptation; L_know per object in the tooltip.
  Series act{{}, kOrange, "L_act"};
  float loss_top = 1e-3f;
  if (snapshot.last_adaptation) {
    for (double v : snapshot.last_adaptation->step_losses) {
      act.values.push_back(static_cast<float>(v));
      if (std::isfinite(v)) loss_top = std::max(loss_top, static_cast<float>(v) * 1.1f);
    }
  }
  ImGui::SameLine();
  ImGui::BeginGroup();
  if (snapshot.last_adaptation && snapshot.last_adaptation->attempted) {
    ImGui::Text("last adaptation, %zu steps%s", act.values.size(),
                snapshot.last_adaptation->rolled_back ? " (rolled back)" : "");
  } else {
    ImGui::Text("adaptation losses");
  }
  DrawLineChart("##losses", {act}, 0.0f, loss_top, size, "no adaptation yet");
  if (ImGui::IsItemHovered() && !snapshot.objects.empty()) {
    ImGui::BeginTooltip();
    for (const FinishedObject& o : snapshot.objects) {
      const AdaptReport* a = o.adaptations.empty() ? nullptr : &o.adaptations.back();
      const double l_act = a != nullptr ? KeptLoss(*a) : 0.0;
      const double l_know = std::isfinite(o.l_know) ? o.l_know : 0.0;
      ImGui::Text("%-16s L_act %.4f  L_know %.4f  L %.4f%s", o.object.c_str(), l_act, l_know,
                  l_act + l_know, a != nullptr && a->rolled_back ? "  rolled back" : "");
    }
    ImGui::EndTooltip();
  }
  ImGui::EndGroup();

  // 6. Retrieval similarity of each object's first view to the pool's top entry.
  Series similarity{{}, kGreen, nullptr};
  for (const FinishedObject& o : snapshot.objects)
    similarity.values.push_back(static_cast<float>(o.retrieval_similarity));
  ImGui::SameLine();
  ImGui::BeginGroup();
  ImGui::Text("retrieval similarity, pool %zu", snapshot.pool_entries);
  DrawLineChart("##retrieval", {similarity}, 0.0f, 1.0f, size,
                snapshot.knowledge_available ? "no object finished" : "knowledge off",
                static_cast<float>(kDefaultNoveltyThreshold));
  if (ImGui::IsItemHovered() && !snapshot.objects.empty()) {
    ImGui::BeginTooltip();
    for (const FinishedObject& o : snapshot.objects) {
      if (std::isfinite(o.retrieval_similarity)) {
        ImGui::Text("%-16s %.3f %s", o.object.c_str(), o.retrieval_similarity,
                    o.retrieval_matched
                        ? ("matched, start o" + std::to_string(o.predicted_group + 1)).c_str()
                        : "new object");
      } else {
        ImGui::Text("%-16s (empty pool)", o.object.c_str());
      }
    }
    ImGui::EndTooltip();
  }
  ImGui::EndGroup();
  ImGui::EndChild();
}

}  // namespace eta::ui
