#pragma once
// The camera views of the displayed step (live or recorded): RGB with every candidate rectangle
// coloured by pass/fail and labelled with S, the object's convex hull and centroid; depth
// colour-mapped with its scale bar; the mask. Hovering a candidate (on the image or in the table)
// shows each criterion, the two score terms and S. The candidate table sorts by any column. A
// toggle (key T) draws the simulator's ground-truth rectangles, so a researcher sees what is
// scored.
#include <string>

#include "ui/displayed_view.hpp"
#include "ui/gl_texture.hpp"

namespace eta::ui {

class CameraPanel {
 public:
  // `metric`: the rectangle metric of this step's candidates when ground truth exists.
  void Draw(const DisplayedView& view, const AnnotationMetric* metric, float width, float height);
  void ToggleTruth() { show_truth_ = !show_truth_; }
  void SetShowTruth(bool show) { show_truth_ = show; }
  bool show_truth() const { return show_truth_; }

 private:
  void Upload(const DisplayedView& view);
  std::string uploaded_key_;
  GlTexture rgb_, depth_, mask_;
  int highlighted_ = -1;  // candidate hovered in the table (drawn thicker on the image)
  bool show_truth_ = false;
};

// Draws `texture` at the cursor scaled to `width`; returns the image's top-left corner and scale.
struct ImagePlacement {
  float x = 0, y = 0, scale = 1;
  bool valid = false;
};
ImagePlacement ShowTexture(const GlTexture& texture, float width);

}  // namespace eta::ui
