// The test robot node: a stand-in for a real cell, served by the Bullet simulation. It runs the
// scenario's SimRobot (sim/robot) in its tabletop (sim/scenario) and speaks the real cell's ROS 1
// protocol to the backend under test: flange goals are solved by the simulated arm's IK and
// "driven" at a speed scaled by the speed-scaling topic (feedback stays at the old pose meanwhile,
// and unreachable goals never complete); the wrist camera's rendered colour and depth are
// published with camera info; the gripper's registers follow the Robotiq 2F protocol. A close
// command issued at a grasp pose runs the simulated grasp in physics (approach, close, lift, hold,
// release) and reports its outcome through gOBJ, while heartbeats keep every stream alive.
//
//   eta_test_robot_node --config FILE [--object NAME] [--seed S] [--domain source|target]
//                       [--depth-encoding 32FC1|16UC1]
//                       [--camera-hz 15] [--speed-mps 0.5]
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>

#include "engine/core/error.hpp"
#include "sim/gl/context.hpp"
#include "sim/real_robot/ros_config.hpp"
#include "sim/real_robot/ros_node.hpp"
#include "sim/scenario/scenario.hpp"
#include "tests/sim/real_robot/node_io.hpp"

namespace eta::ros1::testing {
namespace {

using Clock = std::chrono::steady_clock;

struct NodeOptions {
  std::string config_path, object = "knife", depth_encoding = "32FC1", domain = "target";
  uint64_t seed = 0;
  double camera_hz = 15.0;
  double speed_mps = 0.5;  // TCP speed at speed scaling 1
};

NodeOptions ParseOptions(int argc, char** argv) {
  NodeOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) Fail(ErrorKind::kInvalid, flag, "needs a value");
    const std::string value = argv[++i];
    if (flag == "--config")
      o.config_path = value;
    else if (flag == "--object")
      o.object = value;
    else if (flag == "--seed")
      o.seed = std::stoull(value);
    else if (flag == "--domain")
      o.domain = value;
    else if (flag == "--depth-encoding")
      o.depth_encoding = value;
    else if (flag == "--camera-hz")
      o.camera_hz = std::stod(value);
    else if (flag == "--speed-mps")
      o.speed_mps = std::stod(value);
    else
      Fail(ErrorKind::kInvalid, flag, "unknown flag");
  }
  if (o.config_path.empty()) Fail(ErrorKind::kInvalid, "--config", "required");
  return o;
}

class RobotNode {
 public:
  RobotNode(const NodeOptions& options, const RosRobotConfig& config)
      : options_(options),
        config_(config),
        catalogue_(sim::ObjectCatalogue::Load(sim::DefaultCataloguePath())),
        scenario_(catalogue_, meshes_, Settings(options)),
        io_(config, options.depth_encoding) {
    sim::SimRobotSettings defaults;
    if (!config.flange_to_camera.isApprox(defaults.flange_to_camera, 1e-9) ||
        !config.base_to_world.isApprox(defaults.base_to_world, 1e-9) ||
        std::abs(config.flange_to_tcp_m - defaults.flange_to_tcp_m) > 1e-9) {
      Fail(ErrorKind::kInvalid, options.config_path,
           "the node simulates the default cell geometry only");
    }
    flange_ = CurrentFlange();
    UpdateReport();
    // During a simulated grasp the reported pose follows the palm and the camera keeps streaming.
    scenario_.robot().set_step_observer([this](std::string_view) {
      UpdateReport();
      Heartbeat(false);
    });
    // Feedback and registers go out from their own thread, so a slow render (llvmpipe on a busy
    // machine) does not silence the arm; the camera is as slow as its renderer, as on a real cell.
    publisher_ = std::thread([this] { PublishLoop(); });
  }

  ~RobotNode() {
    quit_ = true;
    if (publisher_.joinable()) publisher_.join();
  }

  void Run() {
    while (true) {  // until killed: the fixture stops the node by its PID
      Serve();
      UpdateReport();
      Heartbeat(true);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

 private:
  static sim::ScenarioSettings Settings(const NodeOptions& options) {
    sim::ScenarioSettings s;
    s.object = options.object;
    s.seed = options.seed;
    s.domain = sim::ParseDomain(options.domain);
    return s;
  }

  Eigen::Isometry3d CurrentFlange() const {
    const sim::SimRobot& robot = scenario_.robot();
    return robot.arm().Forward(robot.joints()) * robot.arm().flange_to_tcp().inverse();
  }

  void Serve() {
    if (io_.TakeStop()) {
      // The arm halts where the feedback says it is (the kinematic twin jumped ahead at the goal).
      moving_ = false;
      scenario_.robot().MoveCameraTo(scenario_.robot().CameraPoseForFlange(flange_));
      gripper_.go = 0;
    }
    if (const auto goal = io_.TakeGoal()) StartMotion(config_.base_to_world * *goal);
    if (moving_ && Clock::now() >= arrive_at_) {
      moving_ = false;
      flange_ = CurrentFlange();
    }
    while (const auto command = io_.TakeGripperCommand()) HandleGripper(*command);
  }

  void StartMotion(const Eigen::Isometry3d& flange_goal) {
    sim::SimRobot& robot = scenario_.robot();
    const MotionResult moved = robot.MoveCameraTo(robot.CameraPoseForFlange(flange_goal));
    if (!moved.ok) {
      std::fprintf(stderr, "robot node: goal unreachable: %s\n", moved.message.c_str());
      return;  // never completes: the backend times out
    }
    const double distance = (flange_goal.translation() - flange_.translation()).norm();
    const double speed = std::max(1e-3, options_.speed_mps * io_.speed_scaling());
    arrive_at_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(distance / speed));
    moving_ = true;
  }

  void HandleGripper(const GripperCommand& c) {
    if (c.act == 0) {
      gripper_ = {};
      return;
    }
    if (gripper_.sta != 3) {
      gripper_.act = 1;
      gripper_.sta = 3;  // activation completes at once in simulation
      gripper_.obj = 3;
    }
    gripper_.go = c.go;
    if (c.go == 0) return;
    gripper_.requested = c.position;
    const double max_opening = scenario_.robot().max_opening_m();
    const bool closing = c.position > gripper_.position + 5;
    if (closing && !moving_) {
      // Close at the pose the arm reached: the grasp, executed in physics by the SimRobot.
      const Eigen::Isometry3d tcp = CurrentFlange() * scenario_.robot().arm().flange_to_tcp();
      WorldGrasp grasp;
      grasp.approach = tcp.linear().col(2);
      grasp.closing_axis = tcp.linear().col(0);
      grasp.centre = tcp.translation() - grasp.approach * config_.insertion_m;
      grasp.opening_m =
          max_opening * (1.0 - static_cast<double>(gripper_.position) / config_.closed_position);
      gripper_.obj = 0;  // moving
      in_grasp_ = true;
      const GraspOutcome outcome = scenario_.robot().ExecuteGrasp(grasp);
      in_grasp_ = false;
      std::fprintf(stderr, "robot node: grasp %s (%s)\n", outcome.success ? "held" : "failed",
                   outcome.message.c_str());
      flange_ = CurrentFlange();
      if (outcome.success) {
        gripper_.obj = 2;
        gripper_.position = static_cast<uint8_t>(
            std::lround(config_.closed_position *
                        (1.0 - std::clamp(outcome.finger_gap_m / max_opening, 0.0, 1.0))));
      } else {
        gripper_.obj = 3;
        gripper_.position = c.position;
      }
    } else {
      gripper_.obj = 3;
      gripper_.position = c.position;
    }
  }

  void UpdateReport() {
    Report report;
    report.flange = in_grasp_ ? CurrentFlange() : flange_;
    const auto q =
        scenario_.robot().arm().SolveFlangeNearest(report.flange, scenario_.robot().joints());
    report.joints = q ? *q : scenario_.robot().joints();
    report.gripper = gripper_;
    std::lock_guard lock(report_mutex_);
    report_ = report;
  }

  void PublishLoop() {
    for (int tick = 0; !quit_; ++tick) {
      Report report;
      {
        std::lock_guard lock(report_mutex_);
        report = report_;
      }
      if (config_.feedback == FeedbackKind::kPose) {
        io_.PublishPose(config_.base_to_world.inverse() * report.flange);
      } else {
        io_.PublishJoints(report.joints);
      }
      if (tick % 2 == 0) io_.PublishGripper(report.gripper);       // 50 Hz
      std::this_thread::sleep_for(std::chrono::milliseconds(10));  // 100 Hz feedback
    }
  }

  void Heartbeat(bool render) {
    const auto now = Clock::now();
    const auto camera_period = std::chrono::duration<double>(1.0 / options_.camera_hz);
    if ((render || in_grasp_) && now - last_camera_ >= camera_period) {
      last_camera_ = now;
      io_.PublishCamera(scenario_.robot().camera().Capture());
    }
  }

  NodeOptions options_;
  RosRobotConfig config_;
  sim::ObjectCatalogue catalogue_;
  sim::MeshLibrary meshes_;
  sim::Scenario scenario_;
  RobotNodeIo io_;
  Eigen::Isometry3d flange_;  // what the feedback reports
  bool moving_ = false, in_grasp_ = false;
  Clock::time_point arrive_at_, last_camera_;
  GripperRegisters gripper_;
  struct Report {
    Eigen::Isometry3d flange = Eigen::Isometry3d::Identity();
    JointVector joints = JointVector::Zero();
    GripperRegisters gripper;
  };
  std::mutex report_mutex_;
  Report report_;
  std::atomic<bool> quit_{false};
  std::thread publisher_;
};

}  // namespace
}  // namespace eta::ros1::testing

int main(int argc, char** argv) {
  using namespace eta;
  try {
    const auto options = ros1::testing::ParseOptions(argc, argv);
    const auto config = ros1::LoadRosRobotConfig(options.config_path);
    ros1::StartRos("eta_test_robot", 10.0);
    auto context = sim::CreateHeadlessContext();
    ros1::testing::RobotNode node(options, config);
    std::fprintf(stderr, "robot node: serving\n");
    node.Run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "robot node: %s\n", e.what());
    return 1;
  }
  return 0;
}
