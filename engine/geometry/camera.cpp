#include "engine/geometry/camera.hpp"

#include <cmath>

namespace eta {

Intrinsics Intrinsics::Scaled(double factor) const {
  Intrinsics k = *this;
  k.width = static_cast<int>(std::lround(width * factor));
  k.height = static_cast<int>(std::lround(height * factor));
  k.fx *= factor;
  k.fy *= factor;
  // Pixel centres are at integers, so the image edge is at -0.5: scale about that edge.
  k.cx = (cx + 0.5) * factor - 0.5;
  k.cy = (cy + 0.5) * factor - 0.5;
  return k;
}

bool Intrinsics::Valid() const {
  return width > 0 && height > 0 && std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0 &&
         std::isfinite(cx) && std::isfinite(cy);
}

CameraPose CameraPose::LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                              const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);
  if (x.norm() < 1e-9) {
    // Looking along `up`: any perpendicular image x axis will do; pick one deterministically.
    x = z.cross(std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY());
  }
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // points "down" in the image, i.e. away from `up`
  CameraPose pose;
  pose.camera_to_world.linear().col(0) = x;
  pose.camera_to_world.linear().col(1) = y;
  pose.camera_to_world.linear().col(2) = z;
  pose.camera_to_world.translation() = eye;
  return pose;
}

std::optional<Eigen::Vector2d> ProjectCamera(const Intrinsics& k, const Eigen::Vector3d& p) {
  if (!(p.z() > 1e-12)) return std::nullopt;
  return Eigen::Vector2d(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
}

Eigen::Vector3d DeprojectCamera(const Intrinsics& k, const Eigen::Vector2d& pixel, double depth) {
  return {(pixel.x() - k.cx) * depth / k.fx, (pixel.y() - k.cy) * depth / k.fy, depth};
}

std::optional<Eigen::Vector2d> ProjectWorld(const Intrinsics& k, const CameraPose& pose,
                                            const Eigen::Vector3d& p_world) {
  return ProjectCamera(k, pose.camera_to_world.inverse() * p_world);
}

Eigen::Vector3d DeprojectWorld(const Intrinsics& k, const CameraPose& pose,
                               const Eigen::Vector2d& pixel, double depth) {
  return pose.camera_to_world * DeprojectCamera(k, pixel, depth);
}

Eigen::Matrix4f OpenGlProjection(const Intrinsics& k, double n, double f) {
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2.0 * k.fx / k.width;
  p(0, 2) = 1.0 - 2.0 * (k.cx + 0.5) / k.width;
  p(1, 1) = 2.0 * k.fy / k.height;
  p(1, 2) = 2.0 * (k.cy + 0.5) / k.height - 1.0;
  p(2, 2) = -(f + n) / (f - n);
  p(2, 3) = -2.0 * f * n / (f - n);
  p(3, 2) = -1.0;
  return p.cast<float>();
}

Eigen::Matrix4f OpenGlView(const CameraPose& pose) {
  Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
  flip(1, 1) = -1.0;
  flip(2, 2) = -1.0;
  return (flip * pose.camera_to_world.inverse().matrix()).cast<float>();
}

double LinearizeDepth(double d, double n, double f) {
  const double z_ndc = 2.0 * d - 1.0;
  return 2.0 * f * n / (f + n - z_ndc * (f - n));
}

}  // namespace eta
