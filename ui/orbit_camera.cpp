#include "ui/orbit_camera.hpp"

#include <algorithm>
#include <cmath>

namespace eta::ui {

void OrbitCamera::Orbit(float dx, float dy) {
  azimuth_rad_ -= dx * 0.008;
  elevation_rad_ = std::clamp(elevation_rad_ + dy * 0.008, -0.2, 1.55);
}

void OrbitCamera::Pan(float dx, float dy, float view_height) {
  const CameraPose pose = Pose();
  // Move the target so the point under the cursor follows it (approximate at the target depth).
  const double metres_per_pixel = 2.0 * distance_ * std::tan(0.35) / std::max(1.0f, view_height);
  const Eigen::Vector3d right = pose.camera_to_world.linear().col(0);
  const Eigen::Vector3d down = pose.camera_to_world.linear().col(1);
  target_ += (-dx * right - dy * down) * metres_per_pixel;
}

void OrbitCamera::Zoom(float steps) {
  distance_ = std::clamp(distance_ * std::pow(0.9, steps), 0.15, 6.0);
}

CameraPose OrbitCamera::Pose() const {
  const Eigen::Vector3d offset(std::cos(elevation_rad_) * std::cos(azimuth_rad_),
                               std::cos(elevation_rad_) * std::sin(azimuth_rad_),
                               std::sin(elevation_rad_));
  return CameraPose::LookAt(target_ + distance_ * offset, target_);
}

}  // namespace eta::ui
