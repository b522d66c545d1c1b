#include "sim/real_robot/ros_gripper.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "engine/core/error.hpp"

namespace eta::ros1 {

int PositionForOpening(double opening_m, double max_opening_m, int closed_position) {
  const double fraction = 1.0 - std::clamp(opening_m / max_opening_m, 0.0, 1.0);
  return static_cast<int>(std::lround(fraction * closed_position));
}

double OpeningForPosition(int position, double max_opening_m, int closed_position) {
  const double fraction = std::clamp(static_cast<double>(position) / closed_position, 0.0, 1.0);
  return max_opening_m * (1.0 - fraction);
}

RosGripper::RosGripper(ros::NodeHandle& node, const RosRobotConfig& config,
                       const Interlock& interlock)
    : config_(config), interlock_(interlock) {
  command_pub_ = node.advertise<robotiq_2f_gripper_control::Robotiq2FGripper_robot_output>(
      config.topics.gripper_command, 4);
  status_sub_ = node.subscribe(config.topics.gripper_status, 4, &RosGripper::OnStatus, this);
}

void RosGripper::OnStatus(
    const robotiq_2f_gripper_control::Robotiq2FGripper_robot_input::ConstPtr& msg) {
  std::lock_guard lock(mutex_);
  status_ = GripperStatus{*msg};
  last_message_ = std::chrono::steady_clock::now();
  ++updates_;
}

void RosGripper::Send(uint8_t act, uint8_t go, uint8_t position) {
  robotiq_2f_gripper_control::Robotiq2FGripper_robot_output command;
  command.rACT = act;
  command.rGTO = go;
  command.rATR = 0;
  command.rPR = position;
  command.rSP = static_cast<uint8_t>(std::lround(config_.gripper_speed * config_.speed_scaling));
  command.rFR = static_cast<uint8_t>(config_.gripper_force);
  command_pub_.publish(command);
  std::lock_guard lock(mutex_);
  last_position_ = position;
}

void RosGripper::Halt() {
  uint8_t position;
  {
    std::lock_guard lock(mutex_);
    position = last_position_;
  }
  Send(1, 0, position);
}

void RosGripper::Activate() {
  const auto current = status();
  if (current && current->registers.gSTA == 3 && current->registers.gACT == 1) return;
  Send(0, 0, 0);  // reset, as the driver's documentation asks before activating
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  Send(1, 0, 0);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(config_.gripper_timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    const auto s = status();
    if (s && s->registers.gSTA == 3) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Fail(ErrorKind::kResource, config_.topics.gripper_status,
       "gripper did not report activation (gSTA = 3) within " +
           std::to_string(config_.gripper_timeout_s) + " s");
}

std::optional<GripperStatus> RosGripper::MoveTo(int position, std::string* why) {
  if (const auto stopped = interlock_.ThrowIfPaused()) {
    if (why) *why = *stopped;
    return std::nullopt;
  }
  const uint8_t target = static_cast<uint8_t>(std::clamp(position, 0, 255));
  uint64_t sent_at;
  {
    std::lock_guard lock(mutex_);
    sent_at = updates_;
  }
  Send(1, 1, target);
  const auto deadline =
      std::chrono::steady_clock::now() +
      std::chrono::duration<double>(config_.gripper_timeout_s / config_.speed_scaling);
  while (true) {
    if (const auto stopped = interlock_.ThrowIfPaused()) {
      Send(1, 0, target);  // rGTO = 0 halts the fingers
      if (why) *why = *stopped;
      return std::nullopt;
    }
    {
      std::lock_guard lock(mutex_);
      // Only a status newer than the command, echoing it, with the motion over, completes it.
      if (status_ && updates_ > sent_at && status_->registers.gPR == target &&
          status_->registers.gGTO == 1 && status_->object() != GripperObject::kMoving) {
        if (status_->fault()) {
          Fail(ErrorKind::kRuntime, config_.topics.gripper_status,
               "gripper fault gFLT = " + std::to_string(status_->registers.gFLT));
        }
        return status_;
      }
    }
    if (std::chrono::steady_clock::now() > deadline) {
      Fail(ErrorKind::kResource, config_.topics.gripper_status,
           "gripper did not finish moving to position " + std::to_string(target) + " in time");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

std::optional<GripperStatus> RosGripper::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

bool RosGripper::WaitReady(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (status() && command_pub_.getNumSubscribers() > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

std::optional<RosGripper::SteadyTime> RosGripper::last_message() const {
  std::lock_guard lock(mutex_);
  return last_message_;
}

}  // namespace eta::ros1
