#include "sim/real_robot/motion_gate.hpp"

#include <cstdio>

namespace eta::ros1 {
namespace {

std::string Describe(const char* what, const Eigen::Vector3d& p, const Eigen::AlignedBox3d& box) {
  char text[256];
  std::snprintf(
      text, sizeof(text),
      "%s (%.3f, %.3f, %.3f) m is outside the workspace box [%.3f, %.3f] x [%.3f, %.3f] x "
      "[%.3f, %.3f]",
      what, p.x(), p.y(), p.z(), box.min().x(), box.max().x(), box.min().y(), box.max().y(),
      box.min().z(), box.max().z());
  return text;
}

}  // namespace

MotionGate::MotionGate(const RosRobotConfig& config) : workspace_(config.workspace) {
  arm_.set_base_to_world(config.base_to_world);
  arm_.set_flange_to_tcp(Eigen::Isometry3d(Eigen::Translation3d(0, 0, config.flange_to_tcp_m)));
}

GateResult MotionGate::Check(const Eigen::Isometry3d& flange_in_world,
                             const JointVector& seed) const {
  GateResult result;
  if (!flange_in_world.matrix().allFinite()) {
    result.reason = "pose has non-finite entries";
    return result;
  }
  const Eigen::Matrix3d r = flange_in_world.linear();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0) {
    result.reason = "pose rotation is not a rotation matrix";
    return result;
  }
  const Eigen::Isometry3d tcp = flange_in_world * arm_.flange_to_tcp();
  if (!workspace_.contains(flange_in_world.translation())) {
    result.reason = Describe("flange", flange_in_world.translation(), workspace_);
    return result;
  }
  if (!workspace_.contains(tcp.translation())) {
    result.reason = Describe("TCP", tcp.translation(), workspace_);
    return result;
  }
  const auto q = arm_.SolveFlangeNearest(flange_in_world, seed);
  if (!q) {
    result.reason = "no IK solution within the joint limits";
    return result;
  }
  result.pose = CheckedFlangePose(flange_in_world, tcp, *q);
  return result;
}

}  // namespace eta::ros1
