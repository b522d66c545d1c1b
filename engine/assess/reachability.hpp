#pragma once
// "Is this grasp pose within the arm's reach?" (docs/method.md §5, third constraint), answered by
// whoever owns the arm: the simulated UR5e's analytic IK, or the real robot's own solver.
//
// A pose asked about is the gripper TCP in the world: z = approach direction (into the object),
// x = closing axis (finger motion), y = z x x. A grasp is reachable when its pre-grasp, grasp and
// lift poses, planned with the arm's own GraspMotion exactly as the robot executes them, all are.
#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <string>

#include "engine/grasp/execution.hpp"
#include "engine/grasp/grasp.hpp"
#include "engine/kinematics/arm.hpp"

namespace eta {

class Reachability {
 public:
  explicit Reachability(GraspMotion motion = {}) : motion_(motion) {}
  virtual ~Reachability() = default;
  // One TCP pose, exactly as given.
  virtual bool Reachable(const Eigen::Isometry3d& tcp_in_world) const = 0;
  virtual std::string name() const = 0;
  const GraspMotion& motion() const { return motion_; }
  // The poses the robot would move through for `grasp` (either half-turn twin), when all three are
  // reachable.
  std::optional<GraspPoses> ReachablePoses(const WorldGrasp& grasp) const {
    return ReachableGraspPoses(grasp, motion_,
                               [this](const Eigen::Isometry3d& tcp) { return Reachable(tcp); });
  }

 private:
  GraspMotion motion_;
};

// Wraps any callable (e.g. a ROS service client on the real robot).
class FunctionReachability : public Reachability {
 public:
  FunctionReachability(std::function<bool(const Eigen::Isometry3d&)> reachable, std::string name,
                       GraspMotion motion = {});
  bool Reachable(const Eigen::Isometry3d& tcp_in_world) const override;
  std::string name() const override { return name_; }

 private:
  std::function<bool(const Eigen::Isometry3d&)> reachable_;
  std::string name_;
};

// The analytic IK of an ArmKinematics (its base pose and flange -> TCP offset included): a pose
// is reachable when some solution lies within the joint limits. The half-turn twin of a
// parallel-jaw grasp is tried by ReachablePoses, for all three poses together.
class IkReachability : public Reachability {
 public:
  explicit IkReachability(ArmKinematics arm, GraspMotion motion = {})
      : Reachability(motion), arm_(std::move(arm)) {}
  bool Reachable(const Eigen::Isometry3d& tcp_in_world) const override;
  std::string name() const override { return "analytic-ik"; }
  const ArmKinematics& arm() const { return arm_; }

 private:
  ArmKinematics arm_;
};

}  // namespace eta
