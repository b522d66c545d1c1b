#include "engine/assess/reachability.hpp"

#include <numbers>
#include <utility>

#include "engine/core/error.hpp"

namespace eta {

FunctionReachability::FunctionReachability(std::function<bool(const Eigen::Isometry3d&)> reachable,
                                           std::string name)
    : reachable_(std::move(reachable)), name_(std::move(name)) {
  if (!reachable_) Fail(ErrorKind::kInvalid, "FunctionReachability", "needs a callable");
}

bool FunctionReachability::Reachable(const Eigen::Isometry3d& tcp_in_world) const {
  return reachable_(tcp_in_world);
}

bool IkReachability::Reachable(const Eigen::Isometry3d& tcp_in_world) const {
  if (arm_.Reachable(tcp_in_world)) return true;
  const Eigen::Isometry3d twin =
      tcp_in_world * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ());
  return arm_.Reachable(twin);
}

Eigen::Isometry3d GraspTcpInWorld(const CameraGrasp& grasp, const CameraPose& camera,
                                  double depth_offset_m) {
  const Eigen::Vector3d z = grasp.approach.normalized();
  // Closing axis made exactly perpendicular to the approach.
  const Eigen::Vector3d x = (grasp.closing_axis - grasp.closing_axis.dot(z) * z).normalized();
  Eigen::Isometry3d tcp_in_camera = Eigen::Isometry3d::Identity();
  tcp_in_camera.linear().col(0) = x;
  tcp_in_camera.linear().col(1) = z.cross(x);
  tcp_in_camera.linear().col(2) = z;
  tcp_in_camera.translation() = grasp.centre + depth_offset_m * z;
  return camera.camera_to_world * tcp_in_camera;
}

}  // namespace eta
