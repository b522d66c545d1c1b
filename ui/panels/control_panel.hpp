#pragma once
// Scenario controls: object, domain and seed; the viewpoint grid (4 observation groups of 3).
#include <string>

#include "ui/sim_worker.hpp"

namespace eta::ui {

class ControlPanel {
 public:
  void Draw(const WorkbenchSnapshot& snapshot, SimWorker& worker);

 private:
  int object_index_ = -1;
  int domain_ = 1;  // 0 source, 1 target
  int seed_ = 0;
};

}  // namespace eta::ui
