#pragma once
// The Robotiq 2F gripper over ROS 1, through its register messages (robotiq_msgs.hpp): activation
// (rACT, waiting for gSTA = 3), go-to commands (rGTO, rPR position, rSP speed, rFR force) and
// completion from the status registers: the position request echoed (gPR) and gOBJ != 0. Object
// detection is the gripper's own: gOBJ = 2 means the fingers stopped on something while closing.
#include <ros/ros.h>

#include <chrono>
#include <mutex>
#include <optional>
#include <string>

#include "sim/real_robot/interlock.hpp"
#include "sim/real_robot/robotiq_msgs.hpp"
#include "sim/real_robot/ros_config.hpp"

namespace eta::ros1 {

enum class GripperObject : uint8_t {
  kMoving = 0,
  kContactOpening = 1,  // stopped while opening: something outside the fingers
  kContactClosing = 2,  // stopped while closing: an object is held
  kAtPosition = 3,      // reached the requested position: nothing in between
};

struct GripperStatus {
  robotiq_2f_gripper_control::Robotiq2FGripper_robot_input registers;
  GripperObject object() const { return static_cast<GripperObject>(registers.gOBJ & 3); }
  bool holding() const { return object() == GripperObject::kContactClosing; }
  bool fault() const { return registers.gFLT != 0; }
};

// Position register <-> finger gap, linear between 0 (open, max_opening) and closed_position.
int PositionForOpening(double opening_m, double max_opening_m, int closed_position);
double OpeningForPosition(int position, double max_opening_m, int closed_position);

class RosGripper {
 public:
  using SteadyTime = std::chrono::steady_clock::time_point;
  RosGripper(ros::NodeHandle& node, const RosRobotConfig& config, const Interlock& interlock);

  // Resets and activates unless the status already says activated. Throws Error(kResource).
  void Activate();
  // Go to `position` (0 open .. 255 closed) and wait until the registers say the motion ended.
  // Returns nullopt on STOP (the message goes to `why`), throws on timeout or a fault.
  std::optional<GripperStatus> MoveTo(int position, std::string* why);
  void Halt();  // rGTO = 0: the fingers stop where they are
  std::optional<GripperStatus> status() const;
  bool WaitReady(double timeout_s);
  std::optional<SteadyTime> last_message() const;

 private:
  void OnStatus(const robotiq_2f_gripper_control::Robotiq2FGripper_robot_input::ConstPtr& msg);
  void Send(uint8_t act, uint8_t go, uint8_t position);
  uint8_t last_position_ = 0;

  const RosRobotConfig& config_;
  const Interlock& interlock_;
  mutable std::mutex mutex_;
  std::optional<GripperStatus> status_;
  std::optional<SteadyTime> last_message_;
  uint64_t updates_ = 0;
  ros::Publisher command_pub_;
  ros::Subscriber status_sub_;
};

}  // namespace eta::ros1
