#pragma once
// The 3D view's camera: orbit about a target (left drag), pan (right or shift+left drag), zoom
// (scroll), focus on a point (double-click).
#include <Eigen/Core>

#include "engine/geometry/camera.hpp"

namespace eta::ui {

class OrbitCamera {
 public:
  void Orbit(float dx_pixels, float dy_pixels);
  void Pan(float dx_pixels, float dy_pixels, float view_height_pixels);
  void Zoom(float scroll_steps);
  void Focus(const Eigen::Vector3d& point) { target_ = point; }
  CameraPose Pose() const;
  const Eigen::Vector3d& target() const { return target_; }
  double distance() const { return distance_; }

 private:
  Eigen::Vector3d target_{-0.15, 0.0, 0.08};
  double azimuth_rad_ = -0.85;
  double elevation_rad_ = 0.55;
  double distance_ = 1.35;
};

}  // namespace eta::ui
