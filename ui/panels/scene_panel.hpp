#pragma once
// The 3D view: the Bullet world (table, object, arm, gripper) and the viewpoint frusta coloured by
// observation group, the current one in white. Rendered with the UI context's own renderer.
#include <memory>

#include "sim/world/scene_renderer.hpp"
#include "ui/orbit_camera.hpp"
#include "ui/sim_worker.hpp"

namespace eta::ui {

class ScenePanel {
 public:
  void Draw(const WorkbenchSnapshot& snapshot, float width, float height);

 private:
  std::unique_ptr<sim::SceneRenderer> renderer_;  // created lazily in the UI context
  OrbitCamera camera_;
};

}  // namespace eta::ui
