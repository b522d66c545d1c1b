#pragma once
// The simulated robot: a UR5e-like arm (engine/kinematics, kinematic — it is posed by inverse
// kinematics, not simulated dynamically), a Robotiq-2F-like parallel gripper simulated in Bullet
// (a kinematic palm and two dynamic fingers on force-limited prismatic joints) and an eye-in-hand
// RGB-D camera rendered from the scene. Implements the engine's Robot and Camera interfaces.
#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/kinematics/arm.hpp"
#include "engine/robot.hpp"
#include "sim/render/depth_noise.hpp"
#include "sim/render/renderer.hpp"
#include "sim/world/scene.hpp"

namespace eta::sim {

class SceneRenderer;

struct GripperSettings {
  double max_opening_m = 0.085;  // Robotiq 2F-85; 0.140 for the 2F-140
  double finger_force_n = 40.0;  // closing force limit per finger
  double closing_speed_mps = 0.12;
  double finger_friction = 1.2;
  double insertion_m = 0.015;  // go this far past the observed surface point along the approach
  // Fingertips stay this far above the table: as low as the annotator's fingers go (docs/method.md
  // §1), so a 5 mm comb is pinched between 1 and 5 mm up.
  double table_clearance_m = 0.001;
  double pre_grasp_distance_m = 0.10;
  double lift_m = 0.10;
  double hold_s = 1.0;
};

struct SimRobotSettings {
  // Off the table edge on the -x side: every default viewpoint (engine/explore) is reachable.
  Eigen::Isometry3d base_to_world = Eigen::Isometry3d(Eigen::Translation3d(-0.60, 0.0, 0.0));
  // Wrist camera on the flange: looks along the flange z axis, offset to the side.
  Eigen::Isometry3d flange_to_camera = Eigen::Isometry3d(Eigen::Translation3d(0.0, -0.07, 0.03));
  double flange_to_tcp_m = 0.16;  // flange to the point between the fingertips
  GripperSettings gripper;
  Intrinsics intrinsics = Intrinsics::D435();
  DepthNoiseSettings depth_noise;  // enabled in the target domain
  LightSettings light;
  uint64_t seed = 0;  // depth noise: with the camera pose, the seed of a picture's noise
};

class SimCamera final : public Camera {
 public:
  SimCamera(const SimScene& scene, const SimRobotSettings& settings);
  ~SimCamera() override;
  Intrinsics intrinsics() const override { return intrinsics_; }
  // Renders the scene from the current pose. Needs a current GL context on the calling thread
  // (the renderer is created on first use and must be destroyed on the same thread).
  Frame Capture() override;
  void set_pose(const CameraPose& pose) { pose_ = pose; }
  const CameraPose& pose() const { return pose_; }

 private:
  const SimScene& scene_;
  Intrinsics intrinsics_;
  DepthNoiseSettings noise_;
  LightSettings light_;
  uint64_t seed_;
  CameraPose pose_;
  int64_t sequence_ = 0;
  std::unique_ptr<SceneRenderer> renderer_;
};

class SimRobot final : public Robot {
 public:
  SimRobot(SimScene& scene, const SimRobotSettings& settings = {});
  ~SimRobot() override;

  std::string name() const override { return "simulated UR5e + 2F gripper"; }
  double max_opening_m() const override { return settings_.gripper.max_opening_m; }
  GraspMotion grasp_motion() const override;
  bool CameraPoseReachable(const CameraPose& pose) const override;
  bool GraspReachable(const WorldGrasp& grasp) const override;
  MotionResult MoveCameraTo(const CameraPose& pose) override;
  GraspOutcome ExecuteGrasp(const WorldGrasp& grasp) override;
  MotionResult Home() override;
  Camera& camera() override { return camera_; }
  const SimCamera& sim_camera() const { return camera_; }

  // Called after every physics step of a grasp execution with the phase name ("approach", "close",
  // "lift", "hold", "release"), so a viewer can animate the attempt or a test can trace it.
  void set_step_observer(std::function<void(std::string_view phase)> observer) {
    step_observer_ = std::move(observer);
  }

  const ArmKinematics& arm() const { return arm_; }
  const JointVector& joints() const { return joints_; }
  // Arm links and gripper, posed as they are now, for the 3D view.
  std::vector<Drawable> Drawables() const;
  // Where the camera would be for a flange pose.
  CameraPose CameraPoseForFlange(const Eigen::Isometry3d& flange_in_world) const;
  // The poses ExecuteGrasp moves through (the reachable half-turn twin), empty when unreachable.
  std::optional<GraspPoses> PlannedPoses(const WorldGrasp& grasp) const;

 private:
  void PlaceGripper(const Eigen::Isometry3d& tcp_in_world, double opening_m);
  struct FingerCommand {
    bool close = false;  // true: close at `value` m/s with the force limit
    double value = 0.0;  // false: hold the opening `value` (metres)
  };
  void MovePalmLinear(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to, double seconds,
                      const FingerCommand& command);
  void StepGripper(const Eigen::Isometry3d& tcp, const FingerCommand& command);
  double FingerGap() const;

  SimScene& scene_;
  SimRobotSettings settings_;
  ArmKinematics arm_;
  JointVector joints_;
  JointVector home_;
  SimCamera camera_;
  int palm_ = -1, left_finger_ = -1, right_finger_ = -1;
  int left_joint_ = -1, right_joint_ = -1;
  Eigen::Isometry3d tcp_to_palm_ = Eigen::Isometry3d::Identity();
  std::shared_ptr<const TriangleMesh> palm_mesh_, finger_mesh_;
  std::array<std::shared_ptr<const TriangleMesh>, 6> link_meshes_;
  std::function<void(std::string_view)> step_observer_;
  std::string_view phase_ = "idle";
};

}  // namespace eta::sim
