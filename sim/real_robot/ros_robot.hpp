#pragma once
// The real robot over ROS 1 behind the engine's Robot and Camera interfaces: the exploration loop,
// scoring, adaptation and sessions drive it exactly as they drive the simulated robot.
//
// Safety, in the order a motion meets it:
// 1. the gate (motion_gate.hpp): workspace box + IK reachability, or the pose is never published;
// 2. dry run (on unless the config disables it): every motion is previewed through the preview
//    hook and sent only when the hook confirms it (headless: printed, confirmed on stdin or by
//    --confirm-all; the GUI poses the Bullet twin at the previewed joints and asks);
// 3. the watchdog: camera, arm feedback or gripper status silent for more than watchdog_s pauses
//    the robot: the waiting call and every later one throw Error(kRuntime) with a message naming
//    the silent stream, so the loop stops, until Resume();
// 4. STOP (Stop(), bound to the GUI's STOP button / key; headless: SIGINT via
//    set_stop_request): cancels the motion in progress (stop topic, gripper halt) and refuses
//    further motion ("stopped by user (STOP)") until Resume();
// 5. speed scaling: published to the driver and applied to the gripper speed and the timeouts.
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/robot.hpp"
#include "sim/real_robot/interlock.hpp"
#include "sim/real_robot/motion_gate.hpp"
#include "sim/real_robot/ros_config.hpp"

namespace ros {
class NodeHandle;
}

namespace eta::ros1 {

class RosArm;
class RosCamera;
class RosGripper;

struct PreviewPose {
  std::string label;  // "viewpoint", "pre-grasp", "grasp", "lift", "home"
  Eigen::Isometry3d flange_in_world;
  Eigen::Isometry3d tcp_in_world;
  JointVector joints;  // the IK solution the gate found (what the Bullet twin shows)
};

struct MotionPreview {
  std::string what;  // "move camera to a viewpoint", "grasp (pre-grasp, grasp, lift)", ...
  std::vector<PreviewPose> poses;
  double speed_scaling = 0;
};

// Returns true to send the motion, false to decline it. Called on the loop's thread.
using PreviewHook = std::function<bool(const MotionPreview&)>;

struct RosRobotStatus {
  InterlockState state = InterlockState::kClear;
  std::string message;  // why stopped / paused
  double camera_silent_s = 0, arm_silent_s = 0, gripper_silent_s = 0;
  int64_t goals_published = 0;
  bool dry_run = true;
};

class RosRobot final : public Robot {
 public:
  // Connects (roscpp must be started: ros_node.hpp), waits up to connect_timeout_s for the camera,
  // arm feedback and gripper status, publishes the speed scaling and activates the gripper.
  // Throws Error(kResource) naming the silent topic.
  explicit RosRobot(const RosRobotConfig& config);
  ~RosRobot() override;

  std::string name() const override { return "ROS 1 robot (" + config_.topics.goal + ")"; }
  double max_opening_m() const override { return config_.max_opening_m; }
  bool CameraPoseReachable(const CameraPose& pose) const override;
  GraspMotion grasp_motion() const override;
  bool GraspReachable(const WorldGrasp& grasp) const override;
  MotionResult MoveCameraTo(const CameraPose& pose) override;
  GraspOutcome ExecuteGrasp(const WorldGrasp& grasp) override;
  MotionResult Home() override;
  Camera& camera() override;

  // Operator controls (thread-safe; the GUI binds them to its STOP button and key).
  void Stop();
  void Resume();  // clears STOP or a pause; a pause only clears once every stream is live again
  RosRobotStatus status() const;
  void set_preview_hook(PreviewHook hook) { preview_ = std::move(hook); }
  // Polled by the watchdog thread every 10 ms; true triggers Stop() (headless SIGINT).
  void set_stop_request(std::function<bool()> requested) { stop_request_ = std::move(requested); }

  const RosRobotConfig& config() const { return config_; }
  const MotionGate& gate() const { return gate_; }
  // The poses a grasp is executed through (engine PlanGraspPoses with grasp_motion(), the half-turn
  // twin the safety gate accepts), each checked; empty with the reason in `why`.
  std::optional<std::vector<CheckedFlangePose>> CheckedGraspPoses(const WorldGrasp& grasp,
                                                                  std::string* why) const;

 private:
  MotionResult MoveChecked(const std::vector<CheckedFlangePose>& poses, const std::string& what,
                           const std::vector<std::string>& labels);
  bool Confirm(const std::vector<CheckedFlangePose>& poses, const std::string& what,
               const std::vector<std::string>& labels);
  JointVector Seed() const;
  CameraPose CameraPoseNow() const;
  void WatchdogLoop();
  std::string SilentStream() const;  // "" when every stream is live

  RosRobotConfig config_;
  MotionGate gate_;
  Interlock interlock_;
  std::unique_ptr<ros::NodeHandle> node_;
  std::unique_ptr<RosArm> arm_;
  std::unique_ptr<RosGripper> gripper_;
  std::unique_ptr<RosCamera> camera_;
  PreviewHook preview_;
  std::function<bool()> stop_request_;
  JointVector last_joints_;
  std::atomic<bool> quit_{false};
  std::thread watchdog_;
};

}  // namespace eta::ros1
