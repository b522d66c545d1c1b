#pragma once
// The wrist RGB-D camera over ROS 1: sensor_msgs/Image colour (rgb8 | bgr8) and aligned depth
// (16UC1 millimetres | 32FC1 metres) with sensor_msgs/CameraInfo, on the RealSense driver's topics
// by default. Capture() pairs the newest colour and depth frames whose stamps differ by at most
// the configured tolerance and that were taken after the arm last stopped (so no frame from
// during a motion is used), and tags the frame with the camera pose the arm reports.
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>

#include "engine/robot.hpp"
#include "sim/real_robot/interlock.hpp"
#include "sim/real_robot/ros_config.hpp"

namespace eta::ros1 {

// Conversions, public for tests: throw Error(kUnsupported / kInvalid) naming the topic.
cv::Mat ImageToRgb(const sensor_msgs::Image& image, const std::string& topic);
cv::Mat ImageToDepthMetres(const sensor_msgs::Image& image, const std::string& topic);
Intrinsics IntrinsicsFromCameraInfo(const sensor_msgs::CameraInfo& info, const std::string& topic);

class RosCamera final : public Camera {
 public:
  using SteadyTime = std::chrono::steady_clock::time_point;
  // `pose_now` gives the camera's current world pose (from the arm's feedback).
  RosCamera(ros::NodeHandle& node, const RosRobotConfig& config, const Interlock& interlock,
            std::function<CameraPose()> pose_now);
  Intrinsics intrinsics() const override;
  // Throws Error(kResource) on timeout, Error(kRuntime) when the interlock pauses.
  Frame Capture() override;

  // Frames stamped before `stamp` are never returned (set when a motion completes).
  void set_not_before(const ros::Time& stamp);
  // Waits for camera info and a synchronised pair; false on timeout.
  bool WaitReady(double timeout_s);
  // When the last colour / depth / info message arrived (steady clock); nullopt = never.
  std::optional<SteadyTime> last_message() const;
  std::string topics() const;

 private:
  void OnRgb(const sensor_msgs::ImageConstPtr& image);
  void OnDepth(const sensor_msgs::ImageConstPtr& image);
  void OnInfo(const sensor_msgs::CameraInfoConstPtr& info);
  // The newest pair within tolerance and not before not_before_; caller holds mutex_.
  std::optional<std::pair<sensor_msgs::ImageConstPtr, sensor_msgs::ImageConstPtr>> FindPair() const;

  const RosRobotConfig& config_;
  const Interlock& interlock_;
  std::function<CameraPose()> pose_now_;
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  std::deque<sensor_msgs::ImageConstPtr> rgb_, depth_;
  std::optional<Intrinsics> intrinsics_;
  ros::Time not_before_;
  std::optional<SteadyTime> last_rgb_, last_depth_;
  int64_t sequence_ = 0;
  ros::Subscriber rgb_sub_, depth_sub_, info_sub_;
};

}  // namespace eta::ros1
