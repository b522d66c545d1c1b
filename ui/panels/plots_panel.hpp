#pragma once
// Plots drawn with Dear ImGui's own PlotLines / PlotHistogram and its draw lists (Debian's 1.86
// has no ImPlot): best S per view step of the current episode against epsilon, EE per object,
// cumulative accuracy (rectangle metric) and grasp success over the sequence, L_act per step of
// the last adaptation (L_act / L_know per object on hover), and each object's retrieval
// similarity against the novelty threshold; and a table of what each object's adaptation
// did: the network's top-1 on the object's t1 view before and after (right or wrong against the
// ground truth, moved or not) and the top-1 accuracy on the source split before and after
// (forgetting).
#include <string>
#include <vector>

#include "ui/sim_worker.hpp"

namespace eta::ui {

// One row of the adaptation table.
struct AdaptationRow {
  std::string object;
  int visit = 1;         // 2: the second time this object was met (placed anew)
  bool current = false;  // the object being explored, adapted with "Adapt now" before finishing
  AdaptationEffect effect;
  std::string note;  // why it was not adapted (empty when it was)
};
// The finished objects in order, then the current one when it was adapted before finishing.
std::vector<AdaptationRow> AdaptationRows(const WorkbenchSnapshot& snapshot);

class PlotsPanel {
 public:
  void Draw(const WorkbenchSnapshot& snapshot, float width, float height);
};

}  // namespace eta::ui
