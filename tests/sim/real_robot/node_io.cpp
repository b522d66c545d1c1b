#include "tests/sim/real_robot/node_io.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Empty.h>
#include <std_msgs/Float64.h>

#include <cmath>
#include <cstring>

#include "engine/core/error.hpp"
#include "sim/real_robot/robotiq_msgs.hpp"
#include "sim/real_robot/ros_arm.hpp"

namespace eta::ros1::testing {

using robotiq_2f_gripper_control::Robotiq2FGripper_robot_input;
using robotiq_2f_gripper_control::Robotiq2FGripper_robot_output;

struct RobotNodeIo::Impl {
  const RosRobotConfig config;
  const std::string depth_encoding;
  ros::NodeHandle node;
  ros::Publisher pose_pub, joint_pub, rgb_pub, depth_pub, info_pub, gripper_pub;
  ros::Subscriber goal_sub, gripper_sub, stop_sub, speed_sub;
  mutable std::mutex mutex;
  std::optional<Eigen::Isometry3d> goal;
  std::vector<GripperCommand> gripper_commands;
  bool stop = false;
  double speed = 1.0;

  Impl(const RosRobotConfig& c, std::string encoding)
      : config(c), depth_encoding(std::move(encoding)) {
    if (config.feedback == FeedbackKind::kPose) {
      pose_pub = node.advertise<geometry_msgs::PoseStamped>(config.topics.feedback, 4);
    } else {
      joint_pub = node.advertise<sensor_msgs::JointState>(config.topics.feedback, 4);
    }
    rgb_pub = node.advertise<sensor_msgs::Image>(config.topics.rgb, 2);
    depth_pub = node.advertise<sensor_msgs::Image>(config.topics.depth, 2);
    info_pub = node.advertise<sensor_msgs::CameraInfo>(config.topics.camera_info, 2);
    gripper_pub = node.advertise<Robotiq2FGripper_robot_input>(config.topics.gripper_status, 4);
    goal_sub = node.subscribe<geometry_msgs::PoseStamped>(
        config.topics.goal, 16, [this](const geometry_msgs::PoseStampedConstPtr& msg) {
          std::lock_guard lock(mutex);
          goal = FromPoseMsg(msg->pose);
        });
    gripper_sub = node.subscribe<Robotiq2FGripper_robot_output>(
        config.topics.gripper_command, 16,
        [this](const Robotiq2FGripper_robot_output::ConstPtr& msg) {
          std::lock_guard lock(mutex);
          gripper_commands.push_back(
              {msg->rACT, msg->rGTO, msg->rATR, msg->rPR, msg->rSP, msg->rFR});
        });
    stop_sub = node.subscribe<std_msgs::Empty>(config.topics.stop, 4,
                                               [this](const std_msgs::EmptyConstPtr&) {
                                                 std::lock_guard lock(mutex);
                                                 stop = true;
                                               });
    speed_sub = node.subscribe<std_msgs::Float64>(config.topics.speed_scaling, 1,
                                                  [this](const std_msgs::Float64ConstPtr& msg) {
                                                    std::lock_guard lock(mutex);
                                                    speed = msg->data;
                                                  });
  }
};

RobotNodeIo::RobotNodeIo(const RosRobotConfig& config, std::string depth_encoding)
    : impl_(std::make_unique<Impl>(config, std::move(depth_encoding))) {
  if (impl_->depth_encoding != "32FC1" && impl_->depth_encoding != "16UC1") {
    Fail(ErrorKind::kInvalid, "--depth-encoding", "expected 32FC1 or 16UC1");
  }
}

RobotNodeIo::~RobotNodeIo() = default;

std::optional<Eigen::Isometry3d> RobotNodeIo::TakeGoal() {
  std::lock_guard lock(impl_->mutex);
  auto goal = impl_->goal;
  impl_->goal.reset();
  return goal;
}

std::optional<GripperCommand> RobotNodeIo::TakeGripperCommand() {
  std::lock_guard lock(impl_->mutex);
  if (impl_->gripper_commands.empty()) return std::nullopt;
  const GripperCommand command = impl_->gripper_commands.front();
  impl_->gripper_commands.erase(impl_->gripper_commands.begin());
  return command;
}

bool RobotNodeIo::TakeStop() {
  std::lock_guard lock(impl_->mutex);
  const bool stop = impl_->stop;
  impl_->stop = false;
  return stop;
}

double RobotNodeIo::speed_scaling() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->speed;
}

void RobotNodeIo::PublishPose(const Eigen::Isometry3d& flange_in_base) {
  geometry_msgs::PoseStamped msg;
  msg.header.stamp = ros::Time::now();
  msg.header.frame_id = impl_->config.frame_id;
  msg.pose = ToPoseMsg(flange_in_base);
  impl_->pose_pub.publish(msg);
}

void RobotNodeIo::PublishJoints(const JointVector& q) {
  sensor_msgs::JointState msg;
  msg.header.stamp = ros::Time::now();
  for (int i = 0; i < 6; ++i) {
    msg.name.push_back(impl_->config.joint_names.empty()
                           ? "joint_" + std::to_string(i + 1)
                           : impl_->config.joint_names[static_cast<size_t>(i)]);
    msg.position.push_back(q[i]);
  }
  impl_->joint_pub.publish(msg);
}

void RobotNodeIo::PublishCamera(const Frame& frame) {
  const ros::Time stamp = ros::Time::now();
  sensor_msgs::Image rgb;
  rgb.header.stamp = stamp;
  rgb.header.frame_id = "camera_color_optical_frame";
  rgb.height = static_cast<uint32_t>(frame.rgb.rows);
  rgb.width = static_cast<uint32_t>(frame.rgb.cols);
  rgb.encoding = "rgb8";
  rgb.step = rgb.width * 3;
  rgb.data.resize(static_cast<size_t>(rgb.step) * rgb.height);
  for (int r = 0; r < frame.rgb.rows; ++r) {
    std::memcpy(&rgb.data[static_cast<size_t>(r) * rgb.step], frame.rgb.ptr(r), rgb.step);
  }
  sensor_msgs::Image depth;
  depth.header = rgb.header;
  depth.height = rgb.height;
  depth.width = rgb.width;
  depth.encoding = impl_->depth_encoding;
  if (depth.encoding == "32FC1") {
    depth.step = depth.width * 4;
    depth.data.resize(static_cast<size_t>(depth.step) * depth.height);
    for (int r = 0; r < frame.depth.rows; ++r) {
      std::memcpy(&depth.data[static_cast<size_t>(r) * depth.step], frame.depth.ptr(r), depth.step);
    }
  } else {  // 16UC1 millimetres, 0 = no reading (the RealSense convention)
    depth.step = depth.width * 2;
    depth.data.resize(static_cast<size_t>(depth.step) * depth.height);
    for (int r = 0; r < frame.depth.rows; ++r) {
      const float* in = frame.depth.ptr<float>(r);
      for (int c = 0; c < frame.depth.cols; ++c) {
        const float metres = in[c];
        const uint16_t mm = std::isfinite(metres) && metres > 0
                                ? static_cast<uint16_t>(std::lround(metres * 1000))
                                : 0;
        std::memcpy(&depth.data[static_cast<size_t>(r) * depth.step + 2 * static_cast<size_t>(c)],
                    &mm, 2);
      }
    }
  }
  sensor_msgs::CameraInfo info;
  info.header = rgb.header;
  info.width = rgb.width;
  info.height = rgb.height;
  info.distortion_model = "plumb_bob";
  info.D = {0, 0, 0, 0, 0};
  info.K = {frame.intrinsics.fx,
            0,
            frame.intrinsics.cx,
            0,
            frame.intrinsics.fy,
            frame.intrinsics.cy,
            0,
            0,
            1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {frame.intrinsics.fx,
            0,
            frame.intrinsics.cx,
            0,
            0,
            frame.intrinsics.fy,
            frame.intrinsics.cy,
            0,
            0,
            0,
            1,
            0};
  impl_->info_pub.publish(info);
  impl_->depth_pub.publish(depth);
  impl_->rgb_pub.publish(rgb);
}

void RobotNodeIo::PublishGripper(const GripperRegisters& g) {
  Robotiq2FGripper_robot_input msg;
  msg.gACT = g.act;
  msg.gGTO = g.go;
  msg.gSTA = g.sta;
  msg.gOBJ = g.obj;
  msg.gFLT = g.flt;
  msg.gPR = g.requested;
  msg.gPO = g.position;
  msg.gCU = g.current;
  impl_->gripper_pub.publish(msg);
}

struct GoalRecorder::Impl {
  ros::NodeHandle node;
  ros::Subscriber sub;
  mutable std::mutex mutex;
  std::vector<Eigen::Isometry3d> goals;
};

GoalRecorder::GoalRecorder(const std::string& topic) : impl_(std::make_unique<Impl>()) {
  impl_->sub = impl_->node.subscribe<geometry_msgs::PoseStamped>(
      topic, 100000, [this](const geometry_msgs::PoseStampedConstPtr& msg) {
        std::lock_guard lock(impl_->mutex);
        impl_->goals.push_back(FromPoseMsg(msg->pose));
      });
}

GoalRecorder::~GoalRecorder() = default;

std::vector<Eigen::Isometry3d> GoalRecorder::goals() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->goals;
}

size_t GoalRecorder::count() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->goals.size();
}

int GoalRecorder::publishers() const { return static_cast<int>(impl_->sub.getNumPublishers()); }

}  // namespace eta::ros1::testing
