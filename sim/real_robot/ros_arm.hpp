#pragma once
// The arm over ROS 1: a goal is the flange (tool0) pose as geometry_msgs/PoseStamped in the arm's
// base frame on a configurable topic; completion is read from a configurable feedback topic, either
// the flange pose (PoseStamped) or the joint state (sensor_msgs/JointState, turned into the
// flange pose by forward kinematics), within position / orientation tolerances. The speed scaling
// goes out latched on its own topic (std_msgs/Float64) and stretches the timeouts; STOP sends
// std_msgs/Empty on the stop topic. Only gate-checked poses can be sent (motion_gate.hpp).
#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <chrono>
#include <mutex>
#include <optional>

#include "engine/robot.hpp"
#include "sim/real_robot/interlock.hpp"
#include "sim/real_robot/motion_gate.hpp"
#include "sim/real_robot/ros_config.hpp"

namespace eta::ros1 {

Eigen::Isometry3d FromPoseMsg(const geometry_msgs::Pose& pose);
geometry_msgs::Pose ToPoseMsg(const Eigen::Isometry3d& pose);

class RosArm {
 public:
  using SteadyTime = std::chrono::steady_clock::time_point;
  RosArm(ros::NodeHandle& node, const RosRobotConfig& config, const ArmKinematics& arm,
         const Interlock& interlock);

  // Publishes the goal and waits for the feedback to match it (or STOP, pause, timeout).
  MotionResult Move(const CheckedFlangePose& goal);
  // Publishes the goal without waiting (STOP's hold-in-place goal).
  void Publish(const CheckedFlangePose& goal);
  void PublishStop();
  void PublishSpeedScaling(double scaling);
  bool WaitReady(double timeout_s);

  std::optional<Eigen::Isometry3d> flange_in_world() const;  // from the last feedback
  std::optional<JointVector> joints() const;                 // joint-state feedback only
  std::optional<SteadyTime> last_message() const;
  // The ROS time at which the last Move() was confirmed complete.
  ros::Time last_arrival() const;
  int64_t goals_published() const;

 private:
  void OnPose(const geometry_msgs::PoseStampedConstPtr& msg);
  void OnJoints(const sensor_msgs::JointStateConstPtr& msg);

  const RosRobotConfig& config_;
  const ArmKinematics& arm_;
  const Interlock& interlock_;
  mutable std::mutex mutex_;
  std::optional<Eigen::Isometry3d> flange_;
  std::optional<JointVector> joints_;
  std::optional<SteadyTime> last_message_;
  ros::Time last_arrival_;
  int64_t goals_published_ = 0;
  uint32_t goal_seq_ = 0;
  ros::Publisher goal_pub_, stop_pub_, speed_pub_;
  ros::Subscriber feedback_sub_;
};

}  // namespace eta::ros1
