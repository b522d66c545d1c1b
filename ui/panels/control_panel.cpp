#include "ui/panels/control_panel.hpp"

#include <imgui.h>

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
      const std::string label = "t" + std::to_string(v.index + 1) + (reachable ? "" : " (x)");
      if (ImGui::Button(label.c_str(), ImVec2(58, 0)) && reachable) {
        worker.Post(WorkerCommand{WorkerCommand::Kind::kMoveToView, {}, v.index});
      }
      if (current_view) ImGui::PopStyleColor();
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
