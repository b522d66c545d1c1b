#pragma once
// Everything the ROS 1 backend needs to know about a real cell: topics, frames, the arm model used
// for the IK safety check, tolerances, timeouts, the workspace box, dry-run and speed scaling.
// Read from a JSON file (`eta explore --robot ros --config FILE`); every key is optional, unknown
// keys are errors. Defaults: a RealSense D435 on the wrist (the realsense2_camera topics), a UR5e
// with its base 0.6 m behind the table centre, a Robotiq 2F-85 on the ros-industrial driver's
// topics, dry run ON.
#include <Eigen/Geometry>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "engine/kinematics/arm.hpp"

namespace eta::ros1 {

struct RosTopics {
  std::string rgb = "/camera/color/image_raw";                     // sensor_msgs/Image rgb8|bgr8
  std::string depth = "/camera/aligned_depth_to_color/image_raw";  // 16UC1 mm | 32FC1 m
  std::string camera_info = "/camera/color/camera_info";           // sensor_msgs/CameraInfo
  std::string goal = "/eta/arm/goal";                              // geometry_msgs/PoseStamped
  std::string feedback = "/eta/arm/pose";                          // PoseStamped | JointState
  std::string gripper_command = "/Robotiq2FGripperRobotOutput";    // robot_output registers
  std::string gripper_status = "/Robotiq2FGripperRobotInput";      // robot_input registers
  std::string speed_scaling = "/eta/arm/speed_scaling";            // std_msgs/Float64, latched
  std::string stop = "/eta/arm/stop";                              // std_msgs/Empty
};

enum class FeedbackKind { kPose, kJointState };

struct RosRobotConfig {
  RosTopics topics;
  FeedbackKind feedback = FeedbackKind::kPose;
  // JointState feedback: the arm's joint names in DH order (empty: the first six positions).
  std::vector<std::string> joint_names;
  // Goals and pose feedback are the flange (tool0) pose in this frame, the arm's base frame.
  std::string frame_id = "base";
  Eigen::Isometry3d base_to_world = Eigen::Isometry3d(Eigen::Translation3d(-0.60, 0.0, 0.0));
  Eigen::Isometry3d flange_to_camera = Eigen::Isometry3d(Eigen::Translation3d(0.0, -0.07, 0.03));
  double flange_to_tcp_m = 0.16;
  JointVector home_joints;  // default: the simulator's home (engine's UR5e convention)
  double max_opening_m = 0.085;

  // Completion: the flange (from pose feedback, or FK of joint feedback) within these of the goal.
  double position_tolerance_m = 0.002;
  double orientation_tolerance_rad = 0.01;
  // RGB and depth frames pair when their stamps differ by at most this.
  double frame_sync_tolerance_s = 0.02;

  double motion_timeout_s = 10.0;  // at speed scaling 1; divided by the scaling
  double camera_timeout_s = 2.0;   // for a frame newer than the end of the last motion
  double gripper_timeout_s = 5.0;
  double connect_timeout_s = 5.0;  // first camera, arm and gripper messages at start-up
  double watchdog_s = 0.5;         // camera / arm / gripper silent longer: the loop pauses

  // Safety: every outgoing flange pose, and the TCP it implies, must lie in this world box and
  // have an IK solution within the joint limits, or it is never published.
  Eigen::AlignedBox3d workspace{Eigen::Vector3d(-0.60, -0.60, 0.0),
                                Eigen::Vector3d(0.50, 0.60, 0.80)};
  bool dry_run = true;          // preview every motion and wait for confirmation
  double speed_scaling = 0.25;  // (0, 1], published to the driver

  // Grasp execution (the same geometry as the simulated robot's).
  double insertion_m = 0.015;
  double pre_grasp_distance_m = 0.10;
  double lift_m = 0.10;
  double hold_s = 1.0;
  double min_tcp_height_m = 0.005;  // safety floor: a TCP below the table top + this is refused
  // Gripper geometry for planning the grasp poses (engine GraspMotion; the simulated 2F's values).
  double table_clearance_m = 0.001;   // fingertips above the table top
  double fingertip_reach_m = 0.012;   // fingertips past the TCP along the approach
  double finger_thickness_m = 0.012;  // along the closing axis
  double pad_width_m = 0.022;         // across it
  int gripper_speed = 128;            // rSP
  int gripper_force = 100;            // rFR
  int closed_position = 230;          // gPO at zero finger gap (2F-85: about 0.37 mm per count)

  // Where the viewpoints look (the object's centre in the world), for eta explore.
  Eigen::Vector3d target = Eigen::Vector3d(0.0, 0.0, 0.03);

  RosRobotConfig();
  void Validate() const;  // throws Error(kInvalid) naming the field
};

nlohmann::json ToJson(const RosRobotConfig& config);
// `where` names the source in errors (the file path).
RosRobotConfig RosRobotConfigFromJson(const nlohmann::json& json, const std::string& where);
RosRobotConfig LoadRosRobotConfig(const std::filesystem::path& path);

}  // namespace eta::ros1
