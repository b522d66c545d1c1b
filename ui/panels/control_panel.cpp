#include "ui/panels/control_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/scenario/overview.hpp"

namespace eta::ui {
namespace {

// GLFW key codes (Dear ImGui 1.86 indexes KeysDown by the backend's codes; letters are ASCII).
constexpr int kKeyR = 'R';
constexpr int kKeyN = 'N';
constexpr int kKeyA = 'A';

}  // namespace

void ControlPanel::LoadObject(const WorkbenchSnapshot& snapshot, SimWorker& worker,
                              int object_index) {
  const auto& entries = worker.catalogue().entries();
  WorkerCommand load = WorkerCommand::Of(WorkerCommand::Kind::kLoadScenario);
  load.scenario = snapshot.scenario;
  load.scenario.object = entries[static_cast<size_t>(object_index)].name;
  load.scenario.domain = domain_ == 0 ? sim::Domain::kSource : sim::Domain::kTarget;
  load.scenario.seed = static_cast<uint64_t>(seed_);
  load.scenario.gripper_max_opening_m = gripper_ == 0 ? 0.085 : 0.140;
  worker.Post(load);
  worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kMoveToView));
}

void ControlPanel::Draw(const WorkbenchSnapshot& snapshot, SimWorker& worker, bool keyboard_free) {
  const auto& entries = worker.catalogue().entries();
  const auto half_width = [] {
    return (ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x) / 2;
  };
  if (entries.empty()) {
    ImGui::TextUnformatted("the object catalogue is empty");
    return;
  }
  if (snapshot.category.empty() && object_index_ < 0) {
    ImGui::TextDisabled("loading the scenario ...");
    return;
  }
  if (object_index_ < 0) {
    // From the first loaded scenario (the worker's initial one).
    object_index_ = 0;
    for (size_t i = 0; i < entries.size(); ++i) {
      if (entries[i].name == snapshot.scenario.object) object_index_ = static_cast<int>(i);
    }
    domain_ = snapshot.scenario.domain == sim::Domain::kSource ? 0 : 1;
    seed_ = static_cast<int>(snapshot.scenario.seed);
    gripper_ = snapshot.scenario.gripper_max_opening_m > 0.1 ? 1 : 0;
  }
  if (!settings_initialised_) {
    settings_ = snapshot.settings;
    settings_initialised_ = true;
  }

  // Robot backend: the loop only sees the Robot interface, so switching changes what it drives,
  // nothing else. The simulated scenario stays loaded as the 3D view's twin.
  ImGui::SetNextItemWidth(-70);
  const int active = snapshot.real_robot_active ? 1 : 0;
  const char* backends[] = {"simulated (Bullet)", "ROS 1 robot"};
  if (ImGui::BeginCombo("backend", backends[active])) {
    for (int i = 0; i < 2; ++i) {
      ImGui::BeginDisabled(i == 1 && !snapshot.real_robot_available);
      if (ImGui::Selectable(i == 1 && !snapshot.real_robot_available
                                ? "ROS 1 robot (not in this build)"
                                : backends[i],
                            active == i) &&
          i != active) {
        WorkerCommand command = WorkerCommand::Of(WorkerCommand::Kind::kSetBackend);
        command.flag = i == 1;
        worker.Post(command);
      }
      ImGui::EndDisabled();
    }
    ImGui::EndCombo();
  }
  ImGui::TextColored(
      snapshot.real_robot_active ? ImVec4(1.0f, 0.6f, 0.2f, 1.0f) : ImVec4(0.4f, 0.9f, 0.5f, 1.0f),
      "active: %s", snapshot.backend.c_str());
  if (snapshot.real_robot_active) {
    // STOP first and biggest; Escape works from anywhere in the window.
    ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.75f, 0.1f, 0.1f, 1.0f));
    if (ImGui::Button("STOP [Esc]", ImVec2(half_width(), 0)) ||
        ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape))) {
      worker.StopRobot();
    }
    ImGui::PopStyleColor();
    ImGui::SameLine();
    if (ImGui::Button("Resume", ImVec2(-1, 0))) worker.ResumeRobot();
    const std::string status = worker.RobotStatus();
    if (!status.empty()) ImGui::TextWrapped("robot: %s", status.c_str());
  }
  if (!snapshot.confirmation.empty()) {
    // The dry run: the motion is sent only when the operator says so.
    ImGui::PushStyleColor(ImGuiCol_ChildBg, ImVec4(0.35f, 0.25f, 0.05f, 1.0f));
    ImGui::BeginChild("##confirm", ImVec2(-1, 8 * ImGui::GetTextLineHeightWithSpacing()), true);
    ImGui::TextWrapped("%s", snapshot.confirmation.c_str());
    if (ImGui::Button("Send motion", ImVec2(half_width(), 0))) worker.AnswerConfirmation(true);
    ImGui::SameLine();
    if (ImGui::Button("Decline", ImVec2(-1, 0))) worker.AnswerConfirmation(false);
    ImGui::EndChild();
    ImGui::PopStyleColor();
  }

  ImGui::Separator();
  const auto& current = entries[static_cast<size_t>(object_index_)];
  ImGui::SetNextItemWidth(-70);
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
  ImGui::RadioButton("source", &domain_, 0);
  ImGui::SameLine();
  ImGui::RadioButton("target domain", &domain_, 1);
  ImGui::SetNextItemWidth(-70);
  ImGui::InputInt("seed", &seed_);
  seed_ = std::max(seed_, 0);
  ImGui::SetNextItemWidth(-70);
  ImGui::Combo("gripper", &gripper_, "Robotiq 2F-85\0Robotiq 2F-140\0");
  if (ImGui::Button("Load scenario", ImVec2(-1, 0))) LoadObject(snapshot, worker, object_index_);

  ImGui::Separator();
  if (!snapshot.loop_available) {
    ImGui::TextWrapped("loop unavailable: %s", snapshot.loop_unavailable_reason.c_str());
  }
  ImGui::BeginDisabled(!snapshot.loop_available);
  const bool can_step = snapshot.loop_available && !snapshot.episode_done && !snapshot.running;
  const bool step_key =
      keyboard_free && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_RightArrow));
  const bool run_key = keyboard_free && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space));
  const float half = (ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x) / 2;
  ImGui::BeginDisabled(!can_step);
  if (ImGui::Button("Step  [->]", ImVec2(half, 0)) || (step_key && can_step)) {
    worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kStep));
  }
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (snapshot.running) {
    if (ImGui::Button("Pause  [Space]", ImVec2(-1, 0)) || run_key) {
      worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kPause));
    }
  } else {
    ImGui::BeginDisabled(!can_step);
    if (ImGui::Button("Run  [Space]", ImVec2(-1, 0)) || (run_key && can_step)) {
      worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kRun));
    }
    ImGui::EndDisabled();
  }
  ImGui::EndDisabled();
  if (ImGui::Button("Reset object [R]", ImVec2(half, 0)) ||
      (keyboard_free && ImGui::IsKeyPressed(kKeyR))) {
    WorkerCommand load = WorkerCommand::Of(WorkerCommand::Kind::kLoadScenario);
    load.scenario = snapshot.scenario;
    worker.Post(load);
    worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kMoveToView));
  }
  ImGui::SameLine();
  if (ImGui::Button("Next object [N]", ImVec2(-1, 0)) ||
      (keyboard_free && ImGui::IsKeyPressed(kKeyN))) {
    object_index_ = (object_index_ + 1) % static_cast<int>(entries.size());
    LoadObject(snapshot, worker, object_index_);
  }
  // Test-time adaptation: automatically after each object (the method), or now, on the pseudo-
  // labels the episode has so far.
  ImGui::BeginDisabled(!snapshot.loop_available || snapshot.running);
  if (ImGui::Button("Adapt now [A]", ImVec2(half, 0)) ||
      (keyboard_free && !snapshot.running && snapshot.loop_available &&
       ImGui::IsKeyPressed(kKeyA))) {
    worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kAdaptNow));
  }
  ImGui::EndDisabled();
  ImGui::SameLine();
  bool auto_adapt = snapshot.auto_adapt;
  if (ImGui::Checkbox("auto", &auto_adapt)) {
    WorkerCommand command = WorkerCommand::Of(WorkerCommand::Kind::kSetAutoAdapt);
    command.flag = auto_adapt;
    worker.Post(command);
  }
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("adapt GNet after every finished object");
  // Which network this object explores with and adapts from (docs/method.md §7).
  if (snapshot.start_network) {
    ImGui::Text("GNet from: %s", snapshot.start_network->Describe().c_str());
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "adaptation mode %s: the network this object explores with and adapts from\n"
          "(source, the consolidated base, or the GNet stored with the matched pool entry)",
          snapshot.adapt_mode.c_str());
  }
  ImGui::BeginDisabled(!snapshot.loop_available || snapshot.running);
  if (ImGui::Button("Reset GNet to source", ImVec2(-1, 0)))
    worker.Post(WorkerCommand::Of(WorkerCommand::Kind::kResetGnet));
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("GNet, the consolidated base and its buffer back to the pretrained weights");
  ImGui::EndDisabled();
  if (snapshot.last_adaptation) {
    const AdaptReport& a = *snapshot.last_adaptation;
    if (a.attempted) {
      ImGui::TextDisabled("adapt #%d: L_act %.3f->%.3f%s", snapshot.adaptations_total,
                          a.loss_before, a.loss_after, a.rolled_back ? " undone" : "");
      if (ImGui::IsItemHovered()) {
        ImGui::SetTooltip("%d pseudo-label(s) from %d view(s), %d steps, %.0f ms%s", a.labels,
                          a.views, a.steps, a.ms,
                          a.rolled_back ? ("; rolled back: " + a.note).c_str() : "");
      }
    } else {
      ImGui::TextDisabled("adaptation skipped: %s", a.note.c_str());
    }
  }
  if (snapshot.knowledge_available) {
    const RetrievalResult& r = snapshot.retrieval;
    if (!r.queried) {
      ImGui::TextDisabled("pool %zu: no first view", snapshot.pool_entries);
    } else if (r.entry < 0) {
      ImGui::TextDisabled("pool empty: new object, o1");
    } else if (r.matched) {
      ImGui::TextDisabled("pool %zu: %s %.3f -> start o%d", snapshot.pool_entries,
                          r.entry_object.c_str(), r.similarity, r.predicted_group + 1);
      ImGui::TextDisabled("  (OPNet o%d, object frame)", r.object_frame_group + 1);
    } else {
      ImGui::TextDisabled("pool %zu: %s %.3f -> new, o1", snapshot.pool_entries,
                          r.entry_object.c_str(), r.similarity);
    }
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "knowledge pool: the first view's top entry and the start group: OPNet's group in the "
          "object's frame, turned by this placement's t1 mask axis (docs/method.md section 4)");
    // The three most similar entries against the novelty threshold, and whether this object
    // started from the top one's stored GNet (docs/method.md §3, §7), each beside its t1 as the
    // encoder saw it; the query's own picture first.
    const float side = ImGui::GetTextLineHeight() * 2.4f;
    const auto picture = [&](size_t slot, const cv::Mat& rgb) {
      if (rgb.empty()) {
        ImGui::Dummy(ImVec2(2 * side, side));
      } else {
        if (uploaded_[slot].data != rgb.data) {
          thumbnails_[slot].Upload(rgb);
          uploaded_[slot] = rgb;
        }
        OpaqueImage(
            thumbnails_[slot].id(),
            ImVec2(side * static_cast<float>(rgb.cols) / static_cast<float>(rgb.rows), side));
      }
      ImGui::SameLine();
    };
    if (r.queried && !r.thumbnail.empty()) {
      picture(0, r.thumbnail);
      ImGui::TextDisabled("this object's t1\n(as the encoder sees it)");
    }
    for (size_t i = 0; i < r.top.size() && i < 3; ++i) {
      const RetrievalCandidate& c = r.top[i];
      const bool loaded = snapshot.start_network &&
                          snapshot.start_network->kind == NetworkStart::Kind::kPoolEntry &&
                          snapshot.start_network->entry == c.entry;
      picture(i + 1, c.thumbnail);
      ImGui::TextDisabled("%zu. #%d %.14s (%.10s)\n%.3f %s %.2f, o%d%s%s", i + 1, c.entry,
                          c.object.c_str(), c.category.c_str(), c.similarity,
                          c.matched ? ">=" : "<", snapshot.novelty_threshold, c.best_group + 1,
                          c.decided ? "" : " (undecided)",
                          loaded ? ", GNet loaded" : (c.has_gnet ? ", +GNet" : ""));
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip(
            "pool entry %d: %s (%s), cosine %.4f %s the novelty threshold, best group o%d%s;\n%s",
            c.entry, c.object.c_str(), c.category.c_str(), c.similarity,
            c.matched ? "at or above" : "below", c.best_group + 1,
            c.decided ? "" : " (its grasp was never decided)",
            loaded ? "this object started from its stored GNet"
                   : (c.has_gnet ? "it stores an adapted GNet" : "it stores no GNet"));
    }
  } else {
    ImGui::TextDisabled("knowledge off");
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("%s", snapshot.knowledge_unavailable_reason.c_str());
  }

  // The method's parameters: applied when an edit finishes (strategy from the next object).
  if (ImGui::CollapsingHeader("Method parameters", ImGuiTreeNodeFlags_DefaultOpen)) {
    bool changed = false;
    const char* strategies[] = {"SE sequential", "RV random viewpoint", "RO random observation",
                                "SO sequential observation", "KR knowledge retrieval"};
    int strategy = static_cast<int>(settings_.strategy);
    ImGui::SetNextItemWidth(-70);
    if (ImGui::Combo("strategy", &strategy, strategies, 5)) {
      settings_.strategy = static_cast<StartStrategy>(strategy);
      changed = true;
    }
    if (settings_.strategy == StartStrategy::kKnowledge && ImGui::IsItemHovered()) {
      ImGui::SetTooltip("without a knowledge module the predicted group is 0 (= SE)");
    }
    const auto slider = [&](const char* label, double* value, double lo, double hi,
                            const char* format) {
      float v = static_cast<float>(*value);
      ImGui::SetNextItemWidth(-70);
      ImGui::SliderFloat(label, &v, static_cast<float>(lo), static_cast<float>(hi), format);
      *value = v;
      if (ImGui::IsItemDeactivatedAfterEdit()) changed = true;
    };
    slider("epsilon", &settings_.assess.quality.epsilon, 0.5, 12.0, "%.2f");
    slider("lambda1", &settings_.assess.quality.lambda1, 1.0, 300.0, "%.0f");
    slider("lambda2", &settings_.assess.quality.lambda2, 1.0, 300.0, "%.0f");
    // The width rule (docs/method.md §5); the candidate table's width reason names it.
    const WidthRule rules[] = {WidthRule::kGgcnn, WidthRule::kOpening, WidthRule::kGripper};
    const char* rule_help[] = {"half-opening in [W_max/10, W_max/4] (GG-CNN's width attribute)",
                               "full opening in [W_max/10, W_max/4]",
                               "full opening from the finger clearance up to W_max"};
    ImGui::SetNextItemWidth(-70);
    if (ImGui::BeginCombo("width rule", ToString(settings_.assess.embodied.width_rule))) {
      for (int i = 0; i < 3; ++i) {
        if (ImGui::Selectable(ToString(rules[i]),
                              settings_.assess.embodied.width_rule == rules[i])) {
          settings_.assess.embodied.width_rule = rules[i];
          changed = true;
        }
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", rule_help[i]);
      }
      ImGui::EndCombo();
    }
    // Candidates (docs/method.md §6): every local maximum of the quality map, this far apart,
    // above this quality, at most this many per view.
    ImGui::SetNextItemWidth(-70);
    ImGui::SliderInt("cands/view", &settings_.candidates_per_view, 1, 500, "%d",
                     ImGuiSliderFlags_Logarithmic);
    if (ImGui::IsItemDeactivatedAfterEdit()) changed = true;
    ImGui::SetNextItemWidth(-70);
    ImGui::SliderInt("peak px", &settings_.candidate_spacing_px, 1, 50);
    if (ImGui::IsItemDeactivatedAfterEdit()) changed = true;
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("minimum distance between two peaks, pixels");
    slider("peak q", &settings_.candidate_threshold, 0.0, 0.95, "%.2f");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("minimum quality of a peak");
    if (ImGui::CollapsingHeader("Robot parameters")) {
      slider("cam min m", &settings_.assess.embodied.camera_min_range_m, 0.05, 1.0, "%.2f");
      slider("cam max m", &settings_.assess.embodied.camera_max_range_m, 0.3, 3.0, "%.2f");
      slider("w min frac", &settings_.assess.embodied.width_min_fraction, 0.0, 0.5, "%.2f");
      slider("w max frac", &settings_.assess.embodied.width_max_fraction, 0.1, 1.0, "%.2f");
      // How a decided grasp is executed (docs/method.md §1); reachability checks those poses.
      int approach = settings_.assess.embodied.grasp_approach == GraspApproach::kVertical ? 0 : 1;
      ImGui::SetNextItemWidth(-70);
      if (ImGui::Combo("approach", &approach, "vertical (planar)\0camera axis\0")) {
        settings_.assess.embodied.grasp_approach =
            approach == 0 ? GraspApproach::kVertical : GraspApproach::kCamera;
        changed = true;
      }
      if (ImGui::Checkbox("check reachability (IK)",
                          &settings_.assess.embodied.check_reachability)) {
        changed = true;
      }
      if (ImGui::Checkbox("execute the grasp in physics", &settings_.execute_grasp)) changed = true;
    }
    if (changed) {
      WorkerCommand set = WorkerCommand::Of(WorkerCommand::Kind::kSetSettings);
      set.settings = settings_;
      worker.Post(set);
    }
  }

  if (ImGui::CollapsingHeader("Viewpoints", ImGuiTreeNodeFlags_DefaultOpen)) {
    int groups = 0;
    for (const auto& v : snapshot.viewpoints) groups = std::max(groups, v.group + 1);
    const float button = std::max(36.0f, (ImGui::GetContentRegionAvail().x - 40) / 3 - 6);
    for (int g = 0; g < groups; ++g) {
      const Eigen::Vector3f c = sim::ObservationGroupColour(g);
      ImGui::TextColored(ImVec4(c.x(), c.y(), c.z(), 1.0f), "o%d", g + 1);
      for (const auto& v : snapshot.viewpoints) {
        if (v.group != g) continue;
        ImGui::SameLine();
        const bool current_view = v.index == snapshot.current_view;
        const bool visited = std::find(snapshot.visited.begin(), snapshot.visited.end(), v.index) !=
                             snapshot.visited.end();
        const bool reachable =
            v.index < static_cast<int>(snapshot.reachable.size()) && snapshot.reachable[v.index];
        int pushed = 0;
        if (current_view) {
          ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.85f, 0.85f, 0.85f, 0.55f));
          ++pushed;
        } else if (visited) {
          ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.25f, 0.25f, 0.28f, 1.0f));
          ++pushed;
        }
        char label[32];
        std::snprintf(label, sizeof(label), "t%d%s", v.index + 1, reachable ? "" : " x");
        if (ImGui::Button(label, ImVec2(button, 0)) && reachable && !snapshot.running) {
          worker.Post(WorkerCommand{WorkerCommand::Kind::kMoveToView, {}, v.index, {}, {}});
        }
        if (ImGui::IsItemHovered()) {
          ImGui::SetTooltip("t%d in o%d: %s%s (click: move the camera there, no loop step)",
                            v.index + 1, v.group + 1, visited ? "visited" : "not visited",
                            reachable ? "" : ", unreachable");
        }
        ImGui::PopStyleColor(pushed);
      }
    }
  }

  if (snapshot.loop_available) {
    std::string order;
    for (size_t i = 0; i < snapshot.order.size(); ++i) {
      const bool seen = i < snapshot.visited.size();
      order += (seen ? "[t" : " t") + std::to_string(snapshot.order[i] + 1) + (seen ? "]" : " ");
    }
    ImGui::TextWrapped("order %s: %s", std::string(ToString(snapshot.settings.strategy)).c_str(),
                       order.c_str());
    ImGui::Text("SG %d   EE %.3f   eps %.2f", snapshot.summary.views_visited, snapshot.summary.ee(),
                snapshot.settings.assess.quality.epsilon);
    if (snapshot.has_decision) {
      ImGui::Text("decision: %s (best S %.3f)", ToString(snapshot.decision.action),
                  std::isfinite(snapshot.decision.best_score) ? snapshot.decision.best_score : 0.0);
    }
    if (snapshot.episode_done) {
      ImGui::TextColored(ImVec4(1.0f, 0.85f, 0.3f, 1.0f), "episode done: %s",
                         snapshot.summary.grasp_attempted
                             ? (snapshot.summary.grasp_success ? "grasp succeeded" : "grasp failed")
                             : "no grasp");
    }
  }
  if (!snapshot.error.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
    ImGui::TextWrapped("%s", snapshot.error.c_str());
    ImGui::PopStyleColor();
  }
}

}  // namespace eta::ui
