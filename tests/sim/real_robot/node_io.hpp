#pragma once
// The ROS side of the test robot node (robot_node.cpp), behind a header free of ROS includes:
// Debian's message headers need C++17 (sim/real_robot/CMakeLists.txt), the simulation side is
// C++20. Subscribes to what the backend sends (flange goals, gripper commands, STOP, speed scaling)
// and publishes what a real cell would: flange pose or joint-state feedback, the camera's colour,
// aligned depth and camera info with one stamp, and the gripper's status registers.
#include <Eigen/Geometry>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "engine/kinematics/arm.hpp"
#include "engine/perception/frame.hpp"
#include "sim/real_robot/ros_config.hpp"

namespace eta::ros1::testing {

struct GripperCommand {
  uint8_t act = 0, go = 0, atr = 0, position = 0, speed = 0, force = 0;
};

struct GripperRegisters {
  uint8_t act = 0, go = 0, sta = 0, obj = 0, flt = 0, requested = 0, position = 0, current = 0;
};

class RobotNodeIo {
 public:
  // depth_encoding: "32FC1" or "16UC1".
  RobotNodeIo(const RosRobotConfig& config, std::string depth_encoding);
  ~RobotNodeIo();

  std::optional<Eigen::Isometry3d> TakeGoal();  // the newest flange goal, in the base frame
  std::optional<GripperCommand> TakeGripperCommand();
  bool TakeStop();
  double speed_scaling() const;

  void PublishPose(const Eigen::Isometry3d& flange_in_base);
  void PublishJoints(const JointVector& q);
  void PublishCamera(const Frame& frame);
  void PublishGripper(const GripperRegisters& registers);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Records every goal published on a topic (for the safety property test), in the base frame.
class GoalRecorder {
 public:
  explicit GoalRecorder(const std::string& topic);
  ~GoalRecorder();
  std::vector<Eigen::Isometry3d> goals() const;
  size_t count() const;
  int publishers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace eta::ros1::testing
