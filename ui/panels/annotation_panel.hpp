#pragma once
// Annotation mode on a recorded step: draw a grasp rectangle by dragging along the closing axis
// (the opening), then set the jaw size; edit it by its handles (both finger ends, the jaw), move
// it by dragging its inside, delete it (Delete key). Several annotators' sets per step, and
// accept/reject votes per rectangle. Saving writes the annotator's Cornell cpos.txt and the votes
// into the session through the worker, which then reports the rectangle metric against the merged
// ground truth.
#include <array>
#include <map>
#include <string>
#include <vector>

#include "engine/grasp/grasp.hpp"
#include "ui/displayed_view.hpp"
#include "ui/gl_texture.hpp"

namespace eta::ui {

class AnnotationPanel {
 public:
  void Draw(const DisplayedView& view, const AnnotationMetric* metric, SimWorker& worker,
            float width, float height, bool keyboard_free);
  void SetAnnotator(const std::string& name);

 private:
  enum class Drag { kNone, kNew, kEnd1, kEnd2, kJaw, kMove };
  void Load(const DisplayedView& view);
  std::vector<ImageGrasp>& Current() { return sets_[annotator_.data()]; }
  void DeleteSelected();
  void Save(const DisplayedView& view, SimWorker& worker);

  std::string loaded_key_;
  std::string texture_key_;
  GlTexture rgb_;
  std::map<std::string, std::vector<ImageGrasp>> sets_;
  std::vector<RectangleVotes> votes_;
  std::array<char, 64> annotator_{'a', 'n', 'n', 'o', 't', 'a', 't', 'o', 'r', '1'};
  std::array<char, 64> voter_{'v', 'o', 't', 'e', 'r', '1'};
  int selected_ = -1;
  Drag drag_ = Drag::kNone;
  Eigen::Vector2d drag_anchor_ = Eigen::Vector2d::Zero();  // image pixels
  float new_jaw_px_ = 20.0f;
  bool dirty_ = false;
  std::string error_;
};

}  // namespace eta::ui
