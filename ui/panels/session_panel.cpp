#include "ui/panels/session_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "engine/core/error.hpp"

namespace eta::ui {
namespace {

std::string SummaryText(const nlohmann::json& s) {
  if (!s.is_object()) return "";
  std::string text = s.value("object", "");
  // Sessions of `eta explore` carry the loop's own one-line message instead of the decision.
  if (!s.contains("decision")) return text + (text.empty() ? "" : " ") + s.value("message", "");
  if (s.contains("viewpoint") && s.at("viewpoint").is_number_integer()) {
    text += " t" + std::to_string(s.at("viewpoint").get<int>() + 1);
  }
  const std::string kind = s.value("kind", "");
  if (kind == "grasp") return text + " grasp";
  const std::string decision = s.contains("decision") && s.at("decision").is_string()
                                   ? s.at("decision").get<std::string>()
                                   : "";
  text += " " + decision;
  if (s.contains("best_score") && s.at("best_score").is_number()) {
    char score[24];
    std::snprintf(score, sizeof(score), " S %.2f", s.at("best_score").get<double>());
    text += score;
  }
  return text;
}

// A step's decision key for comparing two sessions: viewpoint and action.
std::string DecisionKey(const nlohmann::json& s) {
  if (!s.is_object()) return "";
  return s.value("kind", "") + ":" +
         (s.contains("viewpoint") ? s.at("viewpoint").dump() : std::string()) + ":" +
         (s.contains("decision") ? s.at("decision").dump() : std::string());
}

void ObjectsLine(const char* label, const SessionReader& reader) {
  const auto& objects = reader.objects();
  double sg = 0, ee = 0;
  int grasped = 0;
  for (const auto& o : objects) {
    sg += o.value("steps", 0);
    ee += o.value("ee", 0.0);
    grasped += o.value("grasp_success", false) ? 1 : 0;
  }
  const double n = std::max<double>(1, static_cast<double>(objects.size()));
  ImGui::Text("%s: %zu steps, %zu objects, mean SG %.2f, mean EE %.3f, %d grasped", label,
              reader.steps().size(), objects.size(), sg / n, ee / n, grasped);
}

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

void SessionPanel::Open(int which, const std::filesystem::path& dir) {
  error_.clear();
  try {
    SessionReader reader = SessionReader::Open(dir);
    if (which == 0) {
      a_.emplace(std::move(reader));
      std::snprintf(path_a_.data(), path_a_.size(), "%s", dir.string().c_str());
      position_ = 0;
      view_.reset();
      if (!a_->steps().empty()) RequestStep(0);
    } else {
      b_.emplace(std::move(reader));
      std::snprintf(path_b_.data(), path_b_.size(), "%s", dir.string().c_str());
    }
  } catch (const std::exception& e) {
    error_ = e.what();
  }
}

void SessionPanel::OpenNow(const std::filesystem::path& dir, int step) {
  a_.emplace(SessionReader::Open(dir));
  std::snprintf(path_a_.data(), path_a_.size(), "%s", dir.string().c_str());
  const auto& steps = a_->steps();
  const auto it =
      std::find_if(steps.begin(), steps.end(), [&](const StepEntry& e) { return e.index == step; });
  if (it == steps.end()) {
    Fail(ErrorKind::kNotFound, dir.string(), "the session has no step " + std::to_string(step));
  }
  position_ = static_cast<int>(it - steps.begin());
  view_ = LoadSessionView(*a_, step);
  show_in_camera_ = true;
}

void SessionPanel::OpenCompareNow(const std::filesystem::path& dir) {
  b_.emplace(SessionReader::Open(dir));
  std::snprintf(path_b_.data(), path_b_.size(), "%s", dir.string().c_str());
}

void SessionPanel::Reload() {
  if (a_) {
    const int index = a_->steps().empty() ? -1 : a_->steps()[position_].index;
    try {
      a_.emplace(SessionReader::Open(a_->dir()));
      position_ = std::clamp(position_, 0, std::max(0, static_cast<int>(a_->steps().size()) - 1));
      if (index >= 0 && !a_->steps().empty()) RequestStep(position_);
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }
  if (b_) {
    try {
      b_.emplace(SessionReader::Open(b_->dir()));
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }
}

void SessionPanel::RequestStep(int position) {
  if (!a_ || position < 0 || position >= static_cast<int>(a_->steps().size())) return;
  if (pending_.valid()) return;  // one decode at a time; the newest request follows
  pending_position_ = position;
  const SessionReader reader = *a_;
  const int step = a_->steps()[static_cast<size_t>(position)].index;
  pending_ =
      std::async(std::launch::async, [reader, step] { return LoadSessionView(reader, step); });
}

void SessionPanel::PollLoad() {
  if (!pending_.valid() ||
      pending_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
    return;
  }
  try {
    view_ = pending_.get();
  } catch (const std::exception& e) {
    error_ = e.what();
  }
  if (pending_position_ != position_) RequestStep(position_);  // the slider moved meanwhile
}

const DisplayedView* SessionPanel::Selected() const {
  return show_in_camera_ && view_ ? &*view_ : nullptr;
}

void SessionPanel::Draw(const std::filesystem::path& live_session, float width, float height) {
  PollLoad();
  if (path_a_[0] == '\0' && !live_session.empty()) {
    std::snprintf(path_a_.data(), path_a_.size(), "%s", live_session.string().c_str());
  }
  // Left: session A (open, scrub, replay) and B's path; right: A against B, step by step.
  const float left = b_ ? width * 0.5f : width;
  ImGui::BeginChild("session_a", ImVec2(left, height), false);
  const float button = 62;
  ImGui::SetNextItemWidth(std::max(80.0f, left - 2 * button - 24));
  ImGui::InputText("##a", path_a_.data(), path_a_.size());
  ImGui::SameLine();
  if (ImGui::Button("Open A", ImVec2(button, 0))) Open(0, path_a_.data());
  ImGui::SameLine();
  if (ImGui::Button("Reload", ImVec2(button, 0))) Reload();
  if (!error_.empty()) ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "%s", error_.c_str());
  if (!a_) {
    ImGui::TextDisabled("open a session directory (the live run records into %s)",
                        live_session.empty() ? "nowhere" : live_session.string().c_str());
  } else {
    const int count = static_cast<int>(a_->steps().size());
    ObjectsLine("A", *a_);
    if (count > 0) {
      ImGui::Checkbox("in camera panel", &show_in_camera_);
      ImGui::SameLine();
      if (ImGui::Button(playing_ ? "Pause" : "Replay", ImVec2(70, 0))) {
        playing_ = !playing_;
        if (playing_ && position_ >= count - 1) position_ = 0;
        next_advance_s_ = Now() + 1.0 / rate_;
      }
      ImGui::SameLine();
      ImGui::SetNextItemWidth(90);
      ImGui::SliderFloat("steps/s", &rate_, 0.5f, 20.0f, "%.1f");
      int position = position_;
      ImGui::SetNextItemWidth(-1);
      const StepEntry& entry = a_->steps()[static_cast<size_t>(position_)];
      char label[200];
      std::snprintf(label, sizeof(label), "step %d: %s", entry.index,
                    SummaryText(entry.summary).c_str());
      if (ImGui::SliderInt("##step", &position, 0, count - 1, label)) {
        position_ = position;
        playing_ = false;
        RequestStep(position_);
      }
      if (playing_ && Now() >= next_advance_s_) {
        if (position_ + 1 < count) {
          ++position_;
          RequestStep(position_);
          next_advance_s_ = Now() + 1.0 / rate_;
        } else {
          playing_ = false;
        }
      }
    }
    ImGui::SetNextItemWidth(std::max(80.0f, left - button - 16));
    ImGui::InputText("##b", path_b_.data(), path_b_.size());
    ImGui::SameLine();
    if (ImGui::Button("Open B", ImVec2(button, 0))) Open(1, path_b_.data());
    if (b_) ObjectsLine("B", *b_);
  }
  ImGui::EndChild();
  if (a_ && b_) {
    ImGui::SameLine();
    ImGui::BeginChild("compare", ImVec2(0, height), false);
    DrawCompare(height);
    ImGui::EndChild();
  } else if (a_) {
    ImGui::TextDisabled("open a second session (B) to compare its decisions with A");
  }
}

void SessionPanel::DrawCompare(float height) {
  const auto& a = a_->steps();
  const auto& b = b_->steps();
  const size_t rows = std::max(a.size(), b.size());
  int differing = 0;
  for (size_t i = 0; i < rows; ++i) {
    const std::string ka = i < a.size() ? DecisionKey(a[i].summary) : "";
    const std::string kb = i < b.size() ? DecisionKey(b[i].summary) : "";
    differing += ka != kb ? 1 : 0;
  }
  ImGui::Text("%d of %zu steps decided differently", differing, rows);
  if (ImGui::BeginTable(
          "compare", 3, ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY,
          ImVec2(0, std::max(60.0f, height - ImGui::GetTextLineHeightWithSpacing() - 4)))) {
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableSetupColumn("#", ImGuiTableColumnFlags_WidthFixed, 30);
    ImGui::TableSetupColumn("A");
    ImGui::TableSetupColumn("B");
    ImGui::TableHeadersRow();
    for (size_t i = 0; i < rows; ++i) {
      const std::string ka = i < a.size() ? DecisionKey(a[i].summary) : "";
      const std::string kb = i < b.size() ? DecisionKey(b[i].summary) : "";
      ImGui::TableNextRow();
      if (ka != kb) {
        ImGui::TableSetBgColor(ImGuiTableBgTarget_RowBg0, IM_COL32(120, 60, 20, 120));
      }
      ImGui::TableNextColumn();
      ImGui::Text("%zu", i);
      ImGui::TableNextColumn();
      if (i < a.size()) {
        if (ImGui::Selectable(SummaryText(a[i].summary).c_str(), static_cast<int>(i) == position_,
                              ImGuiSelectableFlags_SpanAllColumns)) {
          position_ = static_cast<int>(i);
          RequestStep(position_);
        }
      }
      ImGui::TableNextColumn();
      if (i < b.size()) ImGui::TextUnformatted(SummaryText(b[i].summary).c_str());
    }
    ImGui::EndTable();
  }
}

}  // namespace eta::ui
