#pragma once
// The control bar: robot backend (simulated / ROS 1, with STOP, resume, status and the dry-run
// confirmation of the real robot), scenario, loop controls (Step, Run/Pause, Reset object, Next
// object), the method's parameters (strategy, epsilon, lambda1, lambda2, width rule, candidates per
// view, peak spacing and threshold; applied at the next step) and
// the robot's (gripper, camera working range, grasp execution). Keyboard: Right step, Space
// run/pause, R reset, N next object.
#include <array>

#include "ui/gl_texture.hpp"
#include "ui/sim_worker.hpp"

namespace eta::ui {

class ControlPanel {
 public:
  void Draw(const WorkbenchSnapshot& snapshot, SimWorker& worker, bool keyboard_free);

 private:
  void LoadObject(const WorkbenchSnapshot& snapshot, SimWorker& worker, int object_index);

  int object_index_ = -1;
  int domain_ = 1;
  int seed_ = 0;
  int gripper_ = 0;  // 0: Robotiq 2F-85, 1: 2F-140
  bool settings_initialised_ = false;
  LoopSettings settings_;
  // The retrieval's pictures: this object's t1 as the encoder saw it, then the top 3 entries'.
  std::array<GlTexture, 4> thumbnails_;
  // The picture each texture holds: re-uploaded only when the snapshot's changes. Holding the Mat
  // keeps its buffer alive, so a new picture can never reuse the old address.
  std::array<cv::Mat, 4> uploaded_;
};

}  // namespace eta::ui
