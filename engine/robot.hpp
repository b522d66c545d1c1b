#pragma once
// The only way the method reaches the world: a robot that moves its wrist camera and executes
// grasps, and a camera that captures frames. sim/ (Bullet) and sim/real_robot (ROS 1) implement
// these; the exploration loop, scoring, adaptation and sessions never know which one they drive.
#include <Eigen/Geometry>
#include <string>

#include "engine/geometry/camera.hpp"
#include "engine/grasp/execution.hpp"
#include "engine/grasp/grasp.hpp"
#include "engine/perception/frame.hpp"

namespace eta {

struct MotionResult {
  bool ok = false;
  std::string message;  // why not, when !ok ("unreachable", "timeout", "stopped by user" ...)
};

struct GraspOutcome {
  bool attempted = false;     // false when the motion could not even start (unreachable ...)
  bool success = false;       // object off the table and still between the fingers after the hold
  double lifted_m = 0.0;      // how far the object rose
  double finger_gap_m = 0.0;  // final finger separation (0 = closed on nothing)
  GraspResult result = GraspResult::kNotExecuted;
  std::string message;
};

class Camera {
 public:
  virtual ~Camera() = default;
  virtual Intrinsics intrinsics() const = 0;
  // The camera must be where the robot put it; returns the frame with its pose and stamp.
  virtual Frame Capture() = 0;
};

class Robot {
 public:
  virtual ~Robot() = default;
  virtual std::string name() const = 0;
  // Gripper's maximum opening, metres (Robotiq 2F-85: 0.085).
  virtual double max_opening_m() const = 0;
  // Can the wrist camera be placed here (inverse kinematics within joint limits)?
  virtual bool CameraPoseReachable(const CameraPose& pose) const = 0;
  // How this robot executes a world grasp (docs/method.md §1): the poses of PlanGraspPoses with
  // these settings are the poses ExecuteGrasp moves through.
  virtual GraspMotion grasp_motion() const = 0;
  // Can the gripper execute this grasp (pre-grasp, grasp and lift poses all reachable, for one of
  // the two half-turn twins)?
  virtual bool GraspReachable(const WorldGrasp& grasp) const = 0;
  virtual MotionResult MoveCameraTo(const CameraPose& pose) = 0;
  virtual GraspOutcome ExecuteGrasp(const WorldGrasp& grasp) = 0;
  // Back to the start configuration, gripper open; objects are not touched.
  virtual MotionResult Home() = 0;
  virtual Camera& camera() = 0;
};

}  // namespace eta
