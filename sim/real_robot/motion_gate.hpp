#pragma once
// The one door to the arm: a flange pose becomes publishable only by passing this check (the
// workspace box for the flange and the TCP it implies, then an IK solution within the joint
// limits). RosArm publishes nothing but CheckedFlangePose values, and only MotionGate makes them,
// so an unchecked pose cannot reach the goal topic by construction. No ROS here (unit-testable).
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "engine/kinematics/arm.hpp"
#include "sim/real_robot/ros_config.hpp"

namespace eta::ros1 {

class CheckedFlangePose {
 public:
  const Eigen::Isometry3d& flange_in_world() const { return flange_in_world_; }
  const Eigen::Isometry3d& tcp_in_world() const { return tcp_in_world_; }
  const JointVector& joints() const { return joints_; }  // the IK solution nearest the seed

 private:
  friend class MotionGate;
  CheckedFlangePose(const Eigen::Isometry3d& flange, const Eigen::Isometry3d& tcp,
                    const JointVector& q)
      : flange_in_world_(flange), tcp_in_world_(tcp), joints_(q) {}
  Eigen::Isometry3d flange_in_world_;
  Eigen::Isometry3d tcp_in_world_;
  JointVector joints_;
};

struct GateResult {
  std::optional<CheckedFlangePose> pose;  // set when the pose may be published
  std::string reason;                     // why not, otherwise
};

class MotionGate {
 public:
  explicit MotionGate(const RosRobotConfig& config);
  GateResult Check(const Eigen::Isometry3d& flange_in_world, const JointVector& seed) const;
  const ArmKinematics& arm() const { return arm_; }  // base pose and flange -> TCP included
  const Eigen::AlignedBox3d& workspace() const { return workspace_; }

 private:
  ArmKinematics arm_;
  Eigen::AlignedBox3d workspace_;
};

}  // namespace eta::ros1
