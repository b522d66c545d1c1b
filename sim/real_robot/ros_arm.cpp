#include "sim/real_robot/ros_arm.hpp"

#include <std_msgs/Empty.h>
#include <std_msgs/Float64.h>

#include <algorithm>
#include <cstdio>
#include <thread>

namespace eta::ros1 {

Eigen::Isometry3d FromPoseMsg(const geometry_msgs::Pose& pose) {
  Eigen::Quaterniond q(pose.orientation.w, pose.orientation.x, pose.orientation.y,
                       pose.orientation.z);
  if (q.norm() < 1e-9) q = Eigen::Quaterniond::Identity();
  return Eigen::Translation3d(pose.position.x, pose.position.y, pose.position.z) * q.normalized();
}

geometry_msgs::Pose ToPoseMsg(const Eigen::Isometry3d& pose) {
  geometry_msgs::Pose msg;
  msg.position.x = pose.translation().x();
  msg.position.y = pose.translation().y();
  msg.position.z = pose.translation().z();
  const Eigen::Quaterniond q(pose.linear());
  msg.orientation.x = q.x();
  msg.orientation.y = q.y();
  msg.orientation.z = q.z();
  msg.orientation.w = q.w();
  return msg;
}

RosArm::RosArm(ros::NodeHandle& node, const RosRobotConfig& config, const ArmKinematics& arm,
               const Interlock& interlock)
    : config_(config), arm_(arm), interlock_(interlock) {
  goal_pub_ = node.advertise<geometry_msgs::PoseStamped>(config.topics.goal, 4);
  stop_pub_ = node.advertise<std_msgs::Empty>(config.topics.stop, 4);
  speed_pub_ = node.advertise<std_msgs::Float64>(config.topics.speed_scaling, 1, /*latch=*/true);
  if (config.feedback == FeedbackKind::kPose) {
    feedback_sub_ = node.subscribe(config.topics.feedback, 4, &RosArm::OnPose, this);
  } else {
    feedback_sub_ = node.subscribe(config.topics.feedback, 4, &RosArm::OnJoints, this);
  }
}

void RosArm::OnPose(const geometry_msgs::PoseStampedConstPtr& msg) {
  std::lock_guard lock(mutex_);
  flange_ = config_.base_to_world * FromPoseMsg(msg->pose);
  last_message_ = std::chrono::steady_clock::now();
}

void RosArm::OnJoints(const sensor_msgs::JointStateConstPtr& msg) {
  JointVector q;
  if (config_.joint_names.empty()) {
    if (msg->position.size() < 6) return;
    for (int i = 0; i < 6; ++i) q[i] = msg->position[static_cast<size_t>(i)];
  } else {
    for (int i = 0; i < 6; ++i) {
      const auto it = std::find(msg->name.begin(), msg->name.end(),
                                config_.joint_names[static_cast<size_t>(i)]);
      if (it == msg->name.end()) return;  // e.g. a gripper-only joint state on the same topic
      const size_t index = static_cast<size_t>(it - msg->name.begin());
      if (index >= msg->position.size()) return;
      q[i] = msg->position[index];
    }
  }
  std::lock_guard lock(mutex_);
  joints_ = q;
  flange_ = config_.base_to_world * arm_.FlangeInBase(q);
  last_message_ = std::chrono::steady_clock::now();
}

void RosArm::Publish(const CheckedFlangePose& goal) {
  geometry_msgs::PoseStamped msg;
  msg.header.stamp = ros::Time::now();
  msg.header.frame_id = config_.frame_id;
  {
    std::lock_guard lock(mutex_);
    msg.header.seq = ++goal_seq_;
    ++goals_published_;
  }
  msg.pose = ToPoseMsg(config_.base_to_world.inverse() * goal.flange_in_world());
  goal_pub_.publish(msg);
}

MotionResult RosArm::Move(const CheckedFlangePose& goal) {
  if (const auto stopped = interlock_.ThrowIfPaused()) return {false, *stopped};
  Publish(goal);
  const double timeout_s = config_.motion_timeout_s / config_.speed_scaling;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  double position_error = 0, angle_error = 0;
  while (true) {
    if (const auto stopped = interlock_.ThrowIfPaused()) return {false, *stopped};
    {
      std::lock_guard lock(mutex_);
      if (flange_) {
        position_error = (flange_->translation() - goal.flange_in_world().translation()).norm();
        angle_error =
            Eigen::AngleAxisd(flange_->linear().transpose() * goal.flange_in_world().linear())
                .angle();
        if (position_error <= config_.position_tolerance_m &&
            angle_error <= config_.orientation_tolerance_rad) {
          last_arrival_ = ros::Time::now();
          return {true, ""};
        }
      }
    }
    if (std::chrono::steady_clock::now() > deadline) {
      char text[200];
      std::snprintf(
          text, sizeof(text),
          "timeout: the arm did not reach the goal within %.1f s (still %.1f mm, %.3f rad away)",
          timeout_s, 1000 * position_error, angle_error);
      return {false, text};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void RosArm::PublishStop() { stop_pub_.publish(std_msgs::Empty()); }

void RosArm::PublishSpeedScaling(double scaling) {
  std_msgs::Float64 msg;
  msg.data = scaling;
  speed_pub_.publish(msg);
}

bool RosArm::WaitReady(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard lock(mutex_);
      if (flange_ && goal_pub_.getNumSubscribers() > 0) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

std::optional<Eigen::Isometry3d> RosArm::flange_in_world() const {
  std::lock_guard lock(mutex_);
  return flange_;
}

std::optional<JointVector> RosArm::joints() const {
  std::lock_guard lock(mutex_);
  return joints_;
}

std::optional<RosArm::SteadyTime> RosArm::last_message() const {
  std::lock_guard lock(mutex_);
  return last_message_;
}

ros::Time RosArm::last_arrival() const {
  std::lock_guard lock(mutex_);
  return last_arrival_;
}

int64_t RosArm::goals_published() const {
  std::lock_guard lock(mutex_);
  return goals_published_;
}

}  // namespace eta::ros1
