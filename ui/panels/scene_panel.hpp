#pragma once
// The 3D view: the Bullet world (table, object, arm, gripper), every viewpoint's frustum coloured
// by observation group and by state (current white, planned bright, visited dim, unreachable
// grey) with its t-label, and the chosen grasp (closing axis, fingers, approach). Orbit with left
// drag, pan with right or shift+left drag, zoom with scroll, double-click focuses on the surface
// point under the cursor. Re-rendered only when the world or the camera changed.
#include <memory>
#include <string>

#include "sim/world/scene_renderer.hpp"
#include "ui/orbit_camera.hpp"
#include "ui/sim_worker.hpp"

namespace eta::ui {

class ScenePanel {
 public:
  void Draw(const WorkbenchSnapshot& snapshot, float width, float height);
  // Turns the view as a left drag of `dx` pixels would (the frame-rate measurement's worst case).
  void Orbit(float dx) { camera_.Orbit(dx, 0.0f); }

 private:
  std::unique_ptr<sim::SceneRenderer> renderer_;  // created lazily in the UI context
  OrbitCamera camera_;
  unsigned texture_ = 0;
  std::string rendered_key_;  // what texture_ shows: snapshot version, camera, size
};

}  // namespace eta::ui
