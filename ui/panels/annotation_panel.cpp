#include "ui/panels/annotation_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ui/panels/camera_panel.hpp"

namespace eta::ui {
namespace {

Eigen::Vector2d Direction(const ImageGrasp& g) { return {std::cos(g.angle), -std::sin(g.angle)}; }
Eigen::Vector2d Across(const ImageGrasp& g) { return {std::sin(g.angle), std::cos(g.angle)}; }
Eigen::Vector2d End1(const ImageGrasp& g) { return g.centre() - g.width / 2 * Direction(g); }
Eigen::Vector2d End2(const ImageGrasp& g) { return g.centre() + g.width / 2 * Direction(g); }
Eigen::Vector2d JawHandle(const ImageGrasp& g) { return g.centre() + g.JawSize() / 2 * Across(g); }

// The rectangle whose finger ends are `end1` and `end2` (the angle is left unwrapped while a
// handle is dragged so the ends keep their roles; the Cornell file does not care).
void SetEnds(ImageGrasp& g, const Eigen::Vector2d& end1, const Eigen::Vector2d& end2) {
  const Eigen::Vector2d d = end2 - end1;
  g.x = (end1.x() + end2.x()) / 2;
  g.y = (end1.y() + end2.y()) / 2;
  g.width = std::max(1.0, d.norm());
  if (d.norm() > 1e-6) g.angle = std::atan2(-d.y(), d.x());
}

bool Inside(const ImageGrasp& g, const Eigen::Vector2d& p) {
  const Eigen::Vector2d r = p - g.centre();
  return std::abs(r.dot(Direction(g))) <= g.width / 2 &&
         std::abs(r.dot(Across(g))) <= g.JawSize() / 2;
}

}  // namespace

void AnnotationPanel::SetAnnotator(const std::string& name) {
  std::snprintf(annotator_.data(), annotator_.size(), "%s", name.c_str());
  selected_ = -1;
}

void AnnotationPanel::Load(const DisplayedView& view) {
  const std::string key = view.session.string() + ":" + std::to_string(view.session_step);
  if (key == loaded_key_) return;
  loaded_key_ = key;
  sets_.clear();
  votes_.clear();
  selected_ = -1;
  drag_ = Drag::kNone;
  dirty_ = false;
  error_.clear();
  try {
    // Small text files: read directly (images are not touched).
    const SessionReader reader = SessionReader::Open(view.session);
    for (const auto& [annotator, rectangles] : reader.LoadAnnotations(view.session_step)) {
      auto& set = sets_[annotator];
      for (const auto& r : rectangles) set.push_back(FromRectangle(r));
    }
    votes_ = reader.LoadVotes(view.session_step);
  } catch (const std::exception& e) {
    error_ = e.what();
  }
}

void AnnotationPanel::DeleteSelected() {
  auto& set = Current();
  if (selected_ < 0 || selected_ >= static_cast<int>(set.size())) return;
  set.erase(set.begin() + selected_);
  // Votes follow their rectangle: drop the deleted one's, renumber the later ones.
  std::vector<RectangleVotes> kept;
  for (auto v : votes_) {
    if (v.annotator == annotator_.data()) {
      if (v.rectangle == selected_) continue;
      if (v.rectangle > selected_) --v.rectangle;
    }
    kept.push_back(std::move(v));
  }
  votes_ = std::move(kept);
  selected_ = -1;
  dirty_ = true;
}

void AnnotationPanel::Save(const DisplayedView& view, SimWorker& worker) {
  WorkerCommand save = WorkerCommand::Of(WorkerCommand::Kind::kSaveAnnotation);
  save.annotation.session = view.session;
  save.annotation.step = view.session_step;
  save.annotation.annotator = annotator_.data();
  for (const ImageGrasp& g : Current()) save.annotation.rectangles.push_back(ToRectangle(g));
  // Only votes on rectangles that exist after this save (other annotators' sets are on disk).
  for (const auto& v : votes_) {
    const auto set = sets_.find(v.annotator);
    if (set != sets_.end() && v.rectangle < static_cast<int>(set->second.size()) &&
        (!v.accept.empty() || !v.reject.empty())) {
      save.annotation.votes.push_back(v);
    }
  }
  for (const auto& c : view.decision.candidates) save.annotation.candidates.push_back(c.grasp);
  save.annotation.chosen = view.has_decision ? view.decision.best : -1;
  worker.Post(save);
  dirty_ = false;
}

void AnnotationPanel::Draw(const DisplayedView& view, const AnnotationMetric* metric,
                           SimWorker& worker, float width, float height, bool keyboard_free) {
  if (view.session_step < 0 || view.session.empty()) {
    ImGui::TextWrapped(
        "Annotation works on recorded steps: step the loop (every step is recorded into the live "
        "session) or pick a step in the session browser. Manual camera moves are not recorded.");
    return;
  }
  Load(view);
  if (texture_key_ != view.key) {
    rgb_.Upload(view.rgb);
    texture_key_ = view.key;
  }
  ImGui::Text("%s", view.title.c_str());
  ImGui::SetNextItemWidth(120);
  if (ImGui::InputText("annotator", annotator_.data(), annotator_.size())) selected_ = -1;
  ImGui::SameLine();
  if (ImGui::BeginCombo("##sets", "sets", ImGuiComboFlags_NoPreview)) {
    for (const auto& [name, set] : sets_) {
      const std::string label = name + " (" + std::to_string(set.size()) + ")";
      if (ImGui::Selectable(label.c_str(), name == annotator_.data())) {
        std::snprintf(annotator_.data(), annotator_.size(), "%s", name.c_str());
        selected_ = -1;
      }
    }
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  ImGui::BeginDisabled(annotator_[0] == '\0');
  if (ImGui::Button(dirty_ ? "Save *" : "Save")) Save(view, worker);
  ImGui::EndDisabled();

  // The image with every set's rectangles; the current annotator's editable.
  const float image_width = std::min(width, (height * 0.62f) * 4.0f / 3.0f);
  const ImagePlacement at = ShowTexture(rgb_, image_width);
  if (!at.valid) return;
  const ImVec2 size(image_width, rgb_.height() * at.scale);
  ImGui::SetCursorScreenPos(ImVec2(at.x, at.y));
  ImGui::InvisibleButton("canvas", size);
  const auto to_screen = [&](const Eigen::Vector2d& p) {
    return ImVec2(at.x + static_cast<float>(p.x() + 0.5) * at.scale,
                  at.y + static_cast<float>(p.y() + 0.5) * at.scale);
  };
  const ImVec2 mouse_screen = ImGui::GetIO().MousePos;
  const Eigen::Vector2d mouse((mouse_screen.x - at.x) / at.scale - 0.5,
                              (mouse_screen.y - at.y) / at.scale - 0.5);
  auto& set = Current();
  if (selected_ >= static_cast<int>(set.size())) selected_ = -1;
  const double handle_px = 7.0 / at.scale;
  if (ImGui::IsItemActivated()) {
    drag_ = Drag::kNew;
    drag_anchor_ = mouse;
    if (selected_ >= 0) {
      const ImageGrasp& g = set[static_cast<size_t>(selected_)];
      if ((End1(g) - mouse).norm() < handle_px)
        drag_ = Drag::kEnd1;
      else if ((End2(g) - mouse).norm() < handle_px)
        drag_ = Drag::kEnd2;
      else if ((JawHandle(g) - mouse).norm() < handle_px)
        drag_ = Drag::kJaw;
    }
    if (drag_ == Drag::kNew) {
      for (int i = static_cast<int>(set.size()) - 1; i >= 0; --i) {
        if (Inside(set[static_cast<size_t>(i)], mouse)) {
          selected_ = i;
          drag_ = Drag::kMove;
          drag_anchor_ = mouse - set[static_cast<size_t>(i)].centre();
          break;
        }
      }
    }
  }
  if (ImGui::IsItemActive() && drag_ != Drag::kNone) {
    if (drag_ == Drag::kNew && (mouse - drag_anchor_).norm() > 3.0) {
      ImageGrasp g;
      g.jaw = new_jaw_px_;
      g.quality = 1.0;
      SetEnds(g, drag_anchor_, mouse);
      set.push_back(g);
      selected_ = static_cast<int>(set.size()) - 1;
      drag_ = Drag::kEnd2;
      dirty_ = true;
    } else if (selected_ >= 0 && drag_ != Drag::kNew) {
      ImageGrasp& g = set[static_cast<size_t>(selected_)];
      if (drag_ == Drag::kEnd1) SetEnds(g, mouse, End2(g));
      if (drag_ == Drag::kEnd2) SetEnds(g, End1(g), mouse);
      if (drag_ == Drag::kJaw)
        g.jaw = std::max(2.0, 2.0 * std::abs((mouse - g.centre()).dot(Across(g))));
      if (drag_ == Drag::kMove) {
        g.x = mouse.x() - drag_anchor_.x();
        g.y = mouse.y() - drag_anchor_.y();
      }
      if (ImGui::GetIO().MouseDelta.x != 0 || ImGui::GetIO().MouseDelta.y != 0) dirty_ = true;
    }
  }
  if (ImGui::IsItemDeactivated()) {
    if (drag_ == Drag::kNew) selected_ = -1;  // a click on empty image deselects
    drag_ = Drag::kNone;
  }
  if (keyboard_free && selected_ >= 0 && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Delete))) {
    DeleteSelected();
  }

  ImDrawList* draw = ImGui::GetWindowDrawList();
  // The loop's chosen candidate as a reference, faint.
  if (view.has_decision && view.decision.best_candidate() != nullptr) {
    const GraspRectangle r = view.decision.best_candidate()->rectangle;
    ImVec2 p[4];
    for (int k = 0; k < 4; ++k) p[k] = to_screen(r.corners[k]);
    draw->AddPolyline(p, 4, IM_COL32(255, 220, 40, 140), ImDrawFlags_Closed, 1.0f);
  }
  for (const auto& [name, rectangles] : sets_) {
    const bool mine = name == annotator_.data();
    for (size_t i = 0; i < rectangles.size(); ++i) {
      const GraspRectangle r = ToRectangle(rectangles[i]);
      ImVec2 p[4];
      for (int k = 0; k < 4; ++k) p[k] = to_screen(r.corners[k]);
      const bool selected = mine && static_cast<int>(i) == selected_;
      const ImU32 colour = !mine      ? IM_COL32(170, 120, 255, 170)
                           : selected ? IM_COL32(255, 255, 255, 255)
                                      : IM_COL32(80, 200, 255, 255);
      // Opening edges (0-1, 2-3) thin, jaw edges (1-2, 3-0) thick: where the fingers sit.
      draw->AddLine(p[0], p[1], colour, 1.5f);
      draw->AddLine(p[2], p[3], colour, 1.5f);
      draw->AddLine(p[1], p[2], colour, 3.0f);
      draw->AddLine(p[3], p[0], colour, 3.0f);
      char label[48];
      std::snprintf(label, sizeof(label), "%s#%zu", mine ? "" : (name + " ").c_str(), i);
      draw->AddText(ImVec2(p[0].x + 2, p[0].y - 14), colour, label);
      if (selected) {
        for (const Eigen::Vector2d& h :
             {End1(rectangles[i]), End2(rectangles[i]), JawHandle(rectangles[i])}) {
          const ImVec2 s = to_screen(h);
          draw->AddRectFilled(ImVec2(s.x - 4, s.y - 4), ImVec2(s.x + 4, s.y + 4),
                              IM_COL32(255, 255, 255, 255));
          draw->AddRect(ImVec2(s.x - 4, s.y - 4), ImVec2(s.x + 4, s.y + 4), IM_COL32(0, 0, 0, 255));
        }
      }
    }
  }

  ImGui::SetNextItemWidth(100);
  ImGui::SliderFloat("jaw for new", &new_jaw_px_, 4.0f, 80.0f, "%.0f px");
  if (selected_ >= 0) {
    ImageGrasp& g = set[static_cast<size_t>(selected_)];
    float jaw = static_cast<float>(g.JawSize());
    ImGui::SameLine();
    ImGui::SetNextItemWidth(100);
    if (ImGui::SliderFloat("jaw", &jaw, 2.0f, 120.0f, "%.0f px")) {
      g.jaw = jaw;
      dirty_ = true;
    }
    ImGui::SameLine();
    if (ImGui::Button("Delete [Del]")) DeleteSelected();
  }
  if (selected_ >= 0) {
    // Votes on the selected rectangle.
    auto it = std::find_if(votes_.begin(), votes_.end(), [&](const RectangleVotes& v) {
      return v.annotator == annotator_.data() && v.rectangle == selected_;
    });
    ImGui::SetNextItemWidth(90);
    ImGui::InputText("voter", voter_.data(), voter_.size());
    const auto vote = [&](bool accept) {
      if (voter_[0] == '\0') return;
      if (it == votes_.end()) {
        RectangleVotes v;
        v.annotator = annotator_.data();
        v.rectangle = selected_;
        votes_.push_back(v);
        it = votes_.end() - 1;
      }
      auto& yes = it->accept;
      auto& no = it->reject;
      const std::string name = voter_.data();
      yes.erase(std::remove(yes.begin(), yes.end(), name), yes.end());
      no.erase(std::remove(no.begin(), no.end(), name), no.end());
      (accept ? yes : no).push_back(name);
      dirty_ = true;
    };
    ImGui::SameLine();
    if (ImGui::Button("Accept")) vote(true);
    ImGui::SameLine();
    if (ImGui::Button("Reject")) vote(false);
    if (it != votes_.end()) {
      std::string yes, no;
      for (const auto& v : it->accept) yes += v + " ";
      for (const auto& v : it->reject) no += v + " ";
      ImGui::SameLine();
      ImGui::Text("accept: %s reject: %s", yes.c_str(), no.c_str());
    }
  } else {
    ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyle().Colors[ImGuiCol_TextDisabled]);
    ImGui::TextWrapped("drag along the closing axis to draw; click a rectangle to edit or vote");
    ImGui::PopStyleColor();
  }
  if (!error_.empty()) ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "%s", error_.c_str());
  if (metric != nullptr && metric->session == view.session && metric->step == view.session_step) {
    if (metric->chosen >= 0 && metric->chosen < static_cast<int>(metric->candidate_match.size())) {
      const GraspMatch& m = metric->candidate_match[static_cast<size_t>(metric->chosen)];
      ImGui::Text("ground truth %d rect(s): the chosen grasp is %s (IoU %.2f, %.0f deg)",
                  metric->truth_rectangles, m.correct ? "correct" : "wrong", m.best_iou,
                  m.best_angle_difference * 57.29578);
    } else {
      ImGui::Text("ground truth %d rect(s); this step chose no grasp", metric->truth_rectangles);
    }
    ImGui::Text("session rectangle metric: %d of %d annotated decisions correct",
                metric->session_correct, metric->session_annotated_steps);
  }
}

}  // namespace eta::ui
