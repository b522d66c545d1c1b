#pragma once
// "Is this grasp pose within the arm's reach?" (docs/method.md §5, third constraint), answered by
// whoever owns the arm: the simulated UR5e's analytic IK, or the real robot's own solver.
//
// The pose asked about is the gripper TCP in the world: z = approach direction (into the
// object), x = closing axis (finger motion), y = z x x; origin at the grasp point.
#include <Eigen/Geometry>
#include <functional>
#include <string>

#include "engine/grasp/grasp.hpp"
#include "engine/kinematics/arm.hpp"

namespace eta {

class Reachability {
 public:
  virtual ~Reachability() = default;
  virtual bool Reachable(const Eigen::Isometry3d& tcp_in_world) const = 0;
  virtual std::string name() const = 0;
};

// Wraps any callable (e.g. a ROS service client on the real robot).
class FunctionReachability : public Reachability {
 public:
  FunctionReachability(std::function<bool(const Eigen::Isometry3d&)> reachable, std::string name);
  bool Reachable(const Eigen::Isometry3d& tcp_in_world) const override;
  std::string name() const override { return name_; }

 private:
  std::function<bool(const Eigen::Isometry3d&)> reachable_;
  std::string name_;
};

// The analytic IK of an ArmKinematics (its base pose and flange -> TCP offset included): a pose
// is reachable when some solution lies within the joint limits. A parallel-jaw grasp is
// symmetric under a half turn about the approach, so that twin pose counts as well.
class IkReachability : public Reachability {
 public:
  explicit IkReachability(ArmKinematics arm) : arm_(std::move(arm)) {}
  bool Reachable(const Eigen::Isometry3d& tcp_in_world) const override;
  std::string name() const override { return "analytic-ik"; }
  const ArmKinematics& arm() const { return arm_; }

 private:
  ArmKinematics arm_;
};

// The TCP pose for a camera-frame grasp seen from `camera`: origin at the grasp centre pushed
// `depth_offset_m` further along the approach, axes as described above.
Eigen::Isometry3d GraspTcpInWorld(const CameraGrasp& grasp, const CameraPose& camera,
                                  double depth_offset_m = 0.0);

}  // namespace eta
