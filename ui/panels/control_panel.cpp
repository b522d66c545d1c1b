#include "ui/panels/control_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <vector>

#include "sim/scenario/overview.hpp"

namespace eta::ui {

void ControlPanel::Draw(const WorkbenchSnapshot& snapshot, SimWorker& worker) {
  const auto& entries = worker.catalogue().entries();
  if (object_index_ < 0) {
    object_index_ = 0;
    for (size_t i = 0; i < entries.size(); ++i) {
      if (entries[i].name == snapshot.scenario.object) object_index_ = static_cast<int>(i);
    }
    domain_ = snapshot.scenario.domain == sim::Domain::kSource ? 0 : 1;
    seed_ = static_cast<int>(snapshot.scenario.seed);
  }
  ImGui::TextUnformatted("Scenario");
  const auto& current = entries[object_index_];
  if (ImGui::BeginCombo("object", current.name.c_str())) {
    for (size_t i = 0; i < entries.size(); ++i) {
      const std::string label = entries[i].name + "  [" + entries[i].category + ", " +
                                std::string(sim::ToString(entries[i].set)) + "]";
      if (ImGui::Selectable(label.c_str(), static_cast<int>(i) == object_index_)) {
        object_index_ = static_cast<int>(i);
      }
    }
    ImGui::EndCombo();
  }
  ImGui::RadioButton("source domain", &domain_, 0);
  ImGui::SameLine();
  ImGui::RadioButton("target domain", &domain_, 1);
  ImGui::InputInt("seed", &seed_);
  if (seed_ < 0) seed_ = 0;
  if (ImGui::Button("Load scenario", ImVec2(-1, 0))) {
    WorkerCommand load;
    load.kind = WorkerCommand::Kind::kLoadScenario;
    load.scenario = snapshot.scenario;
    load.scenario.object = entries[object_index_].name;
    load.scenario.domain = domain_ == 0 ? sim::Domain::kSource : sim::Domain::kTarget;
    load.scenario.seed = static_cast<uint64_t>(seed_);
    worker.Post(load);
    worker.Post(WorkerCommand{WorkerCommand::Kind::kMoveToView, {}, 0});
  }
  ImGui::Separator();
  ImGui::TextUnformatted("Viewpoints (observation groups o1..o4)");
  int groups = 0;
  for (const auto& v : snapshot.viewpoints) groups = std::max(groups, v.group + 1);
  for (int g = 0; g < groups; ++g) {
    const Eigen::Vector3f c = sim::ObservationGroupColour(g);
    ImGui::TextColored(ImVec4(c.x(), c.y(), c.z(), 1.0f), "o%d", g + 1);
    for (const auto& v : snapshot.viewpoints) {
      if (v.group != g) continue;
      ImGui::SameLine();
      const bool current_view = v.index == snapshot.current_view;
      const bool reachable = v.index < static_cast<int>(snapshot.reachable.size()) &&
                             snapshot.reachable[v.index];
      if (current_view) ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.9f, 0.9f, 0.9f, 0.5f));
      char label[32];
      std::snprintf(label, sizeof(label), "t%d%s", v.index + 1, reachable ? "" : " (x)");
      if (ImGui::Button(label, ImVec2(58, 0)) && reachable) {
        worker.Post(WorkerCommand{WorkerCommand::Kind::kMoveToView, {}, v.index});
      }
      if (current_view) ImGui::PopStyleColor();
    }
  }
  ImGui::Separator();
  ImGui::TextUnformatted("Exploration loop (Algorithm 1)");
  if (!snapshot.loop_available) {
    ImGui::TextWrapped("unavailable: %s", snapshot.loop_unavailable_reason.c_str());
  } else {
    ImGui::BeginDisabled(snapshot.episode_done);
    // Right arrow steps, Space runs the episode to its end (help: F1).
    const bool step_key = ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_RightArrow)) &&
                          !ImGui::GetIO().WantTextInput;
    const bool run_key = ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space)) &&
                         !ImGui::GetIO().WantTextInput;
    if (ImGui::Button("Step (->)", ImVec2(120, 0)) || (step_key && !snapshot.episode_done)) {
      worker.Post(WorkerCommand{WorkerCommand::Kind::kStep, {}, 0});
    }
    ImGui::SameLine();
    if (ImGui::Button("Run episode (Space)", ImVec2(-1, 0)) || (run_key && !snapshot.episode_done)) {
      worker.Post(WorkerCommand{WorkerCommand::Kind::kRunEpisode, {}, 0});
    }
    ImGui::EndDisabled();
    if (ImGui::Button("Reset object", ImVec2(-1, 0))) {
      WorkerCommand load;
      load.kind = WorkerCommand::Kind::kLoadScenario;
      load.scenario = snapshot.scenario;
      worker.Post(load);
    }
    std::string order;
    for (size_t i = 0; i < snapshot.order.size(); ++i) {
      const bool seen = i < snapshot.visited.size();
      order += (seen ? "[t" : " t") + std::to_string(snapshot.order[i] + 1) + (seen ? "]" : " ");
    }
    ImGui::TextWrapped("order: %s", order.c_str());
    ImGui::Text("epsilon %.2f   steps %d   EE %.3f", snapshot.epsilon, snapshot.summary.views_visited,
                snapshot.summary.ee());
    if (snapshot.has_decision) {
      ImGui::Text("view decision: %s (best S %.3f)", ToString(snapshot.decision.action),
                  std::isfinite(snapshot.decision.best_score) ? snapshot.decision.best_score : 0.0);
      if (ImGui::BeginTable("candidates", 4,
                            ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY |
                                ImGuiTableFlags_Sortable,
                            ImVec2(0, 150))) {
        ImGui::TableSetupColumn("#");
        ImGui::TableSetupColumn("S");
        ImGui::TableSetupColumn("q");
        ImGui::TableSetupColumn("result");
        ImGui::TableHeadersRow();
        std::vector<const CandidateRecord*> rows;
        for (const auto& c : snapshot.decision.candidates) rows.push_back(&c);
        if (ImGuiTableSortSpecs* sort = ImGui::TableGetSortSpecs(); sort && sort->SpecsCount > 0) {
          const int column = sort->Specs[0].ColumnIndex;
          const bool ascending = sort->Specs[0].SortDirection == ImGuiSortDirection_Ascending;
          std::stable_sort(rows.begin(), rows.end(), [&](const CandidateRecord* a, const CandidateRecord* b) {
            const auto key = [&](const CandidateRecord* c) {
              if (column == 1) return c->score.valid ? c->score.score : -1.0;
              if (column == 2) return c->grasp.quality;
              return static_cast<double>(c->index);
            };
            return ascending ? key(a) < key(b) : key(a) > key(b);
          });
        }
        for (const CandidateRecord* c : rows) {
          ImGui::TableNextRow();
          ImGui::TableNextColumn();
          ImGui::Text("%d", c->index);
          ImGui::TableNextColumn();
          if (c->score.valid) {
            ImGui::Text("%.2f", c->score.score);
          } else {
            ImGui::TextDisabled("-");
          }
          ImGui::TableNextColumn();
          ImGui::Text("%.2f", c->grasp.quality);
          ImGui::TableNextColumn();
          ImGui::TextUnformatted(c->kept ? "kept" : c->drop_reason.c_str());
        }
        ImGui::EndTable();
      }
    }
    for (size_t i = snapshot.step_log.size() > 6 ? snapshot.step_log.size() - 6 : 0;
         i < snapshot.step_log.size(); ++i) {
      ImGui::TextWrapped("%s", snapshot.step_log[i].c_str());
    }
  }
  ImGui::Separator();
  ImGui::TextWrapped("%s", snapshot.status.c_str());
  if (!snapshot.error.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
    ImGui::TextWrapped("%s", snapshot.error.c_str());
    ImGui::PopStyleColor();
  }
}

}  // namespace eta::ui
