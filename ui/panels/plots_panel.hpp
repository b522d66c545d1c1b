#pragma once
// Plots drawn with Dear ImGui's own PlotLines / PlotHistogram and its draw lists (Debian's 1.86
// has no ImPlot): best S per view step of the current episode against epsilon, EE per object
// over the sequence, and the cumulative grasp success rate.
#include "ui/sim_worker.hpp"

namespace eta::ui {

class PlotsPanel {
 public:
  void Draw(const WorkbenchSnapshot& snapshot, float width, float height);
};

}  // namespace eta::ui
