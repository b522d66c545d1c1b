#pragma once
// Plots drawn with Dear ImGui's own PlotLines / PlotHistogram and its draw lists (Debian's 1.86
// has no ImPlot): best S per view step of the current episode against epsilon, EE per object,
// cumulative accuracy (rectangle metric) and grasp success over the sequence, L_act per step of
// the last adaptation (L_act / L_know per object on hover), and each object's retrieval
// similarity against the 0.95 novelty threshold.
#include "ui/sim_worker.hpp"

namespace eta::ui {

class PlotsPanel {
 public:
  void Draw(const WorkbenchSnapshot& snapshot, float width, float height);
};

}  // namespace eta::ui
