#include "sim/real_robot/ros_robot.hpp"

#include <ros/ros.h>

#include <cstdio>

#include "engine/core/error.hpp"
#include "sim/real_robot/ros_arm.hpp"
#include "sim/real_robot/ros_camera.hpp"
#include "sim/real_robot/ros_gripper.hpp"

namespace eta::ros1 {
namespace {

using Clock = std::chrono::steady_clock;

double SilentSeconds(const std::optional<Clock::time_point>& last, Clock::time_point now) {
  return last ? std::chrono::duration<double>(now - *last).count() : 1e9;
}

}  // namespace

RosRobot::RosRobot(const RosRobotConfig& config) : config_(config), gate_(config_) {
  config_.Validate();
  last_joints_ = config_.home_joints;
  node_ = std::make_unique<ros::NodeHandle>();
  arm_ = std::make_unique<RosArm>(*node_, config_, gate_.arm(), interlock_);
  gripper_ = std::make_unique<RosGripper>(*node_, config_, interlock_);
  camera_ =
      std::make_unique<RosCamera>(*node_, config_, interlock_, [this] { return CameraPoseNow(); });
  const double t = config_.connect_timeout_s;
  if (!arm_->WaitReady(t)) {
    Fail(ErrorKind::kResource, config_.topics.feedback + " / " + config_.topics.goal,
         "no arm feedback (or no driver subscribed to the goal topic) within " + std::to_string(t) +
             " s");
  }
  if (!gripper_->WaitReady(t)) {
    Fail(ErrorKind::kResource, config_.topics.gripper_status,
         "no gripper status (or no driver subscribed to the command topic) within " +
             std::to_string(t) + " s");
  }
  if (!camera_->WaitReady(t)) {
    Fail(ErrorKind::kResource, camera_->topics() + " / " + config_.topics.camera_info,
         "no synchronised colour/depth pair with camera info within " + std::to_string(t) + " s");
  }
  arm_->PublishSpeedScaling(config_.speed_scaling);
  gripper_->Activate();
  watchdog_ = std::thread([this] { WatchdogLoop(); });
}

RosRobot::~RosRobot() {
  quit_ = true;
  if (watchdog_.joinable()) watchdog_.join();
}

Camera& RosRobot::camera() { return *camera_; }

CameraPose RosRobot::CameraPoseNow() const {
  CameraPose pose;
  const auto flange = arm_->flange_in_world();
  pose.camera_to_world =
      (flange ? *flange
              : gate_.arm().Forward(config_.home_joints) * gate_.arm().flange_to_tcp().inverse()) *
      config_.flange_to_camera;
  return pose;
}

JointVector RosRobot::Seed() const {
  if (const auto q = arm_->joints()) return *q;
  return last_joints_;
}

std::string RosRobot::SilentStream() const {
  const auto now = Clock::now();
  char text[256];
  const auto describe = [&](const char* what, const std::string& topic, double silent) {
    std::snprintf(
        text, sizeof(text),
        "watchdog: the %s has been silent for %.2f s (limit %.2f s, %s); the loop is "
        "paused and no motion will be sent until the stream is back and Resume() is called",
        what, silent, config_.watchdog_s, topic.c_str());
    return std::string(text);
  };
  if (const double s = SilentSeconds(camera_->last_message(), now); s > config_.watchdog_s) {
    return describe("camera", camera_->topics(), s);
  }
  if (const double s = SilentSeconds(arm_->last_message(), now); s > config_.watchdog_s) {
    return describe("arm", config_.topics.feedback, s);
  }
  if (const double s = SilentSeconds(gripper_->last_message(), now); s > config_.watchdog_s) {
    return describe("gripper", config_.topics.gripper_status, s);
  }
  return "";
}

void RosRobot::WatchdogLoop() {
  while (!quit_) {
    if (stop_request_ && stop_request_() && interlock_.state() != InterlockState::kStopped) Stop();
    if (interlock_.state() == InterlockState::kClear) {
      if (std::string silent = SilentStream(); !silent.empty()) {
        interlock_.Pause(silent);
        ROS_ERROR("%s", silent.c_str());
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void RosRobot::Stop() {
  interlock_.Stop("stopped by user (STOP)");
  arm_->PublishStop();
  gripper_->Halt();
  // Drivers that only know goals stop on a goal at the current pose (gate permitting).
  if (const auto flange = arm_->flange_in_world()) {
    if (const GateResult hold = gate_.Check(*flange, Seed()); hold.pose) arm_->Publish(*hold.pose);
  }
}

void RosRobot::Resume() {
  if (interlock_.state() == InterlockState::kPaused && !SilentStream().empty()) return;
  interlock_.Clear();
}

RosRobotStatus RosRobot::status() const {
  RosRobotStatus s;
  s.state = interlock_.state();
  s.message = interlock_.message();
  const auto now = Clock::now();
  s.camera_silent_s = SilentSeconds(camera_->last_message(), now);
  s.arm_silent_s = SilentSeconds(arm_->last_message(), now);
  s.gripper_silent_s = SilentSeconds(gripper_->last_message(), now);
  s.goals_published = arm_->goals_published();
  s.dry_run = config_.dry_run;
  return s;
}

bool RosRobot::CameraPoseReachable(const CameraPose& pose) const {
  return gate_.Check(pose.camera_to_world * config_.flange_to_camera.inverse(), Seed())
      .pose.has_value();
}

GraspMotion RosRobot::grasp_motion() const {
  GraspMotion motion;
  motion.insertion_m = config_.insertion_m;
  motion.table_clearance_m = config_.table_clearance_m;
  motion.table_height_m = 0.0;  // the cell's world frame has the table top at z = 0
  motion.fingertip_reach_m = config_.fingertip_reach_m;
  motion.finger_outer_half_span_m = config_.max_opening_m / 2 + config_.finger_thickness_m;
  motion.pad_half_width_m = config_.pad_width_m / 2;
  motion.finger_thickness_m = config_.finger_thickness_m;
  motion.pre_grasp_distance_m = config_.pre_grasp_distance_m;
  motion.lift_m = config_.lift_m;
  return motion;
}

std::optional<std::vector<CheckedFlangePose>> RosRobot::CheckedGraspPoses(const WorldGrasp& grasp,
                                                                          std::string* why) const {
  if (!HasFiniteAxes(grasp)) {
    *why = "grasp has non-finite or zero axes";
    return std::nullopt;
  }
  const Eigen::Isometry3d to_flange = gate_.arm().flange_to_tcp().inverse();
  const char* labels[] = {"pre-grasp", "grasp", "lift"};
  for (bool half_turn : {false, true}) {
    const GraspPoses poses = PlanGraspPoses(grasp, grasp_motion(), half_turn);
    if (poses.grasp.translation().z() < config_.min_tcp_height_m) {
      *why = "grasp TCP below the safety floor (grasp.min_tcp_height_m " +
             std::to_string(config_.min_tcp_height_m) + " m)";
      return std::nullopt;
    }
    std::vector<CheckedFlangePose> checked;
    JointVector seed = Seed();
    const Eigen::Isometry3d* tcp[] = {&poses.pre_grasp, &poses.grasp, &poses.lift};
    for (size_t i = 0; i < 3; ++i) {
      const GateResult r = gate_.Check(*tcp[i] * to_flange, seed);
      if (!r.pose) {
        *why = std::string(labels[i]) + " pose rejected by the safety gate: " + r.reason;
        break;
      }
      seed = r.pose->joints();
      checked.push_back(*r.pose);
    }
    if (checked.size() == 3) return checked;
  }
  return std::nullopt;
}

bool RosRobot::GraspReachable(const WorldGrasp& grasp) const {
  std::string why;
  return CheckedGraspPoses(grasp, &why).has_value();
}

bool RosRobot::Confirm(const std::vector<CheckedFlangePose>& poses, const std::string& what,
                       const std::vector<std::string>& labels) {
  if (!config_.dry_run) return true;
  if (!preview_) return false;
  MotionPreview preview;
  preview.what = what;
  preview.speed_scaling = config_.speed_scaling;
  for (size_t i = 0; i < poses.size(); ++i) {
    preview.poses.push_back(
        {labels[i], poses[i].flange_in_world(), poses[i].tcp_in_world(), poses[i].joints()});
  }
  return preview_(preview);
}

MotionResult RosRobot::MoveChecked(const std::vector<CheckedFlangePose>& poses,
                                   const std::string& what,
                                   const std::vector<std::string>& labels) {
  if (!Confirm(poses, what, labels)) {
    return {false,
            preview_
                ? "declined by the operator (dry run)"
                : "dry run: no preview hook to confirm the motion (set dry_run false in the config "
                  "or confirm interactively)"};
  }
  for (const auto& pose : poses) {
    const MotionResult moved = arm_->Move(pose);
    if (!moved.ok) return moved;
    last_joints_ = pose.joints();
    camera_->set_not_before(arm_->last_arrival());
  }
  return {true, ""};
}

MotionResult RosRobot::MoveCameraTo(const CameraPose& pose) {
  if (const auto stopped = interlock_.ThrowIfPaused()) return {false, *stopped};
  const GateResult checked =
      gate_.Check(pose.camera_to_world * config_.flange_to_camera.inverse(), Seed());
  if (!checked.pose) return {false, "viewpoint rejected by the safety gate: " + checked.reason};
  return MoveChecked({*checked.pose}, "move the camera to a viewpoint", {"viewpoint"});
}

MotionResult RosRobot::Home() {
  if (const auto stopped = interlock_.ThrowIfPaused()) return {false, *stopped};
  const Eigen::Isometry3d flange =
      gate_.arm().Forward(config_.home_joints) * gate_.arm().flange_to_tcp().inverse();
  const GateResult checked = gate_.Check(flange, Seed());
  if (!checked.pose) return {false, "home pose rejected by the safety gate: " + checked.reason};
  return MoveChecked({*checked.pose}, "return home", {"home"});
}

GraspOutcome RosRobot::ExecuteGrasp(const WorldGrasp& grasp) {
  GraspOutcome outcome;
  if (const auto stopped = interlock_.ThrowIfPaused()) {
    outcome.message = *stopped;
    return outcome;
  }
  if (grasp.opening_m > config_.max_opening_m) {
    outcome.result = GraspResult::kUnreachable;
    outcome.message = "grasp needs a wider opening than the gripper has";
    return outcome;
  }
  std::string why;
  const auto planned = CheckedGraspPoses(grasp, &why);
  if (!planned) {
    outcome.result = GraspResult::kUnreachable;
    outcome.message = why;
    return outcome;
  }
  const std::vector<CheckedFlangePose>& checked = *planned;
  const std::vector<std::string> labels = {"pre-grasp", "grasp", "lift"};
  if (!Confirm(checked, "grasp: pre-grasp, approach, close, lift", labels)) {
    outcome.message = "grasp declined by the operator (dry run)";
    return outcome;
  }
  outcome.attempted = true;
  const auto release = [&] { gripper_->MoveTo(0, &why); };
  const double approach_gap = grasp.ApproachOpening(config_.max_opening_m);
  if (!gripper_->MoveTo(
          PositionForOpening(approach_gap, config_.max_opening_m, config_.closed_position), &why)) {
    outcome.message = why;
    return outcome;
  }
  // Motions were confirmed together: send them one by one without asking again.
  for (size_t i = 0; i < 2; ++i) {
    const MotionResult moved = arm_->Move(checked[i]);
    if (!moved.ok) {
      outcome.message = labels[i] + ": " + moved.message;
      return outcome;
    }
    last_joints_ = checked[i].joints();
  }
  const auto closed = gripper_->MoveTo(255, &why);
  if (!closed) {
    outcome.message = why;
    return outcome;
  }
  const MotionResult lifted = arm_->Move(checked[2]);
  if (!lifted.ok) {
    outcome.message = "lift: " + lifted.message;
    release();
    return outcome;
  }
  last_joints_ = checked[2].joints();
  const auto hold_end = Clock::now() + std::chrono::duration<double>(config_.hold_s);
  while (Clock::now() < hold_end) {
    if (const auto stopped = interlock_.ThrowIfPaused()) {
      outcome.message = *stopped;
      return outcome;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto held = gripper_->status();
  outcome.finger_gap_m =
      held ? OpeningForPosition(held->registers.gPO, config_.max_opening_m, config_.closed_position)
           : 0.0;
  // The gripper's own object detection decides: still stopped on something after lift and hold.
  outcome.success = held && held->holding() && outcome.finger_gap_m > 0.001;
  outcome.lifted_m = outcome.success ? config_.lift_m : 0.0;  // no object tracking on a real cell
  outcome.result = outcome.success     ? GraspResult::kLifted
                   : closed->holding() ? GraspResult::kSlipped
                                       : GraspResult::kClosedOnNothing;
  outcome.message = outcome.success     ? "lifted and held (gripper reports an object, gOBJ = 2)"
                    : closed->holding() ? "object not held after lift (gOBJ no longer 2)"
                                        : "fingers closed on nothing (gOBJ = 3)";
  release();
  return outcome;
}

}  // namespace eta::ros1
