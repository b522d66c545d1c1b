#include "app/robot_binding.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "engine/core/error.hpp"
#include "engine/perception/depth_plane_segmenter.hpp"

#ifdef ETA_HAVE_ROS
#include "sim/real_robot/ros_node.hpp"
#include "sim/real_robot/ros_robot.hpp"
#endif

namespace eta::app {
namespace {

#ifdef ETA_HAVE_ROS
// A signal handler can only reach static storage: the one flag SIGINT sets. The robot's watchdog
// polls it and turns it into STOP.
std::atomic<bool> g_sigint_received{false};

extern "C" void OnSigint(int) { g_sigint_received.store(true); }

// Installs the STOP handler for the robot's lifetime (SA_RESETHAND: a second Ctrl-C kills).
class SigintStop {
 public:
  SigintStop() {
    struct sigaction action {};
    action.sa_handler = OnSigint;
    action.sa_flags = SA_RESETHAND;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_);
  }
  ~SigintStop() { sigaction(SIGINT, &previous_, nullptr); }

 private:
  struct sigaction previous_ {};
};

struct RealRobot {
  SigintStop sigint;
  std::unique_ptr<ros1::RosRobot> robot;
};

// The preview as text: what moves, then one line per pose (TCP, approach, joints).
std::string DescribePreview(const ros1::MotionPreview& preview) {
  char line[256];
  std::snprintf(line, sizeof(line), "dry run: %s (speed scaling %.2f)\n", preview.what.c_str(),
                preview.speed_scaling);
  std::string text = line;
  for (const auto& p : preview.poses) {
    const Eigen::Vector3d t = p.tcp_in_world.translation();
    const Eigen::Vector3d z = p.tcp_in_world.linear().col(2);
    const Eigen::Vector3d x = p.tcp_in_world.linear().col(0);
    std::snprintf(
        line, sizeof(line),
        "  %-10s TCP (%.4f, %.4f, %.4f) m, approach (%.2f, %.2f, %.2f), closing (%.3f, %.3f, "
        "%.3f), joints [%.3f %.3f %.3f %.3f %.3f %.3f] rad\n",
        p.label.c_str(), t.x(), t.y(), t.z(), z.x(), z.y(), z.z(), x.x(), x.y(), x.z(), p.joints[0],
        p.joints[1], p.joints[2], p.joints[3], p.joints[4], p.joints[5]);
    text += line;
  }
  return text;
}

void PrintPreview(const ros1::MotionPreview& preview) {
  std::fputs(DescribePreview(preview).c_str(), stderr);
}

std::string DescribeStatus(const ros1::RosRobotStatus& status) {
  const char* state = status.state == ros1::InterlockState::kClear     ? "clear"
                      : status.state == ros1::InterlockState::kStopped ? "STOPPED"
                                                                       : "paused";
  char line[256];
  std::snprintf(line, sizeof(line), "%s%s%s (silent: camera %.2f s, arm %.2f s, gripper %.2f s)",
                state, status.message.empty() ? "" : ": ", status.message.c_str(),
                status.camera_silent_s, status.arm_silent_s, status.gripper_silent_s);
  return line;
}

ros1::PreviewHook HeadlessPreview(bool confirm_all, ros1::RosRobot* robot) {
  auto all = std::make_shared<bool>(confirm_all);
  return [all, robot](const ros1::MotionPreview& preview) {
    PrintPreview(preview);
    if (*all) {
      std::fprintf(stderr, "  confirmed (--confirm-all)\n");
      return true;
    }
    while (true) {
      std::fprintf(stderr, "  send it? [y]es / [n]o / [a]ll from now / [q] STOP: ");
      std::string answer;
      if (!std::getline(std::cin, answer)) {  // no operator (stdin closed): nothing moves
        robot->Stop();
        return false;
      }
      if (answer == "y" || answer == "yes") return true;
      if (answer == "n" || answer == "no") return false;
      if (answer == "a" || answer == "all") {
        *all = true;
        return true;
      }
      if (answer == "q") {
        robot->Stop();
        return false;
      }
    }
  };
}
#endif

}  // namespace

RobotBindingOptions ReadRobotBindingOptions(Args& args) {
  RobotBindingOptions options;
  options.kind = args.ValueOr("--robot", "sim");
  if (const auto config = args.Value("--config")) options.config = *config;
  options.confirm_all = args.Flag("--confirm-all");
  if (options.kind != "sim" && options.kind != "ros") {
    Fail(ErrorKind::kInvalid, "--robot", "expected sim or ros, got '" + options.kind + "'");
  }
  if (options.kind == "sim" && (options.config || options.confirm_all)) {
    Fail(ErrorKind::kInvalid, options.config ? "--config" : "--confirm-all",
         "only applies to --robot ros");
  }
  return options;
}

RobotBinding MakeRobotBinding(const RobotBindingOptions& options, sim::Scenario& scenario,
                              std::shared_ptr<const Reachability> simulated_reachability) {
  RobotBinding backend;
  if (options.kind == "sim") {
    backend.robot = &scenario.robot();
    backend.reachability = std::move(simulated_reachability);
    return backend;
  }
#ifdef ETA_HAVE_ROS
  const ros1::RosRobotConfig config =
      options.config ? ros1::LoadRosRobotConfig(*options.config) : ros1::RosRobotConfig{};
  ros1::StartRos("eta", config.connect_timeout_s);
  auto real = std::make_shared<RealRobot>();
  real->robot = std::make_unique<ros1::RosRobot>(config);
  ros1::RosRobot* robot = real->robot.get();
  robot->set_preview_hook(HeadlessPreview(options.confirm_all, robot));
  robot->set_stop_request([] { return g_sigint_received.load(); });
  std::fprintf(stderr,
               "robot: %s, dry run %s, speed scaling %.2f, workspace [%.2f %.2f] x [%.2f %.2f] x "
               "[%.2f %.2f] m\n",
               robot->name().c_str(), config.dry_run ? "ON" : "off", config.speed_scaling,
               config.workspace.min().x(), config.workspace.max().x(), config.workspace.min().y(),
               config.workspace.max().y(), config.workspace.min().z(), config.workspace.max().z());
  backend.robot = robot;
  backend.reachability =
      std::make_shared<IkReachability>(robot->gate().arm(), robot->grasp_motion());
  backend.segmenter = std::make_unique<DepthPlaneSegmenter>();
  backend.target = config.target;
  OperatorControls controls;
  controls.stop = [robot] { robot->Stop(); };
  controls.resume = [robot] { robot->Resume(); };
  controls.status = [robot] { return DescribeStatus(robot->status()); };
  controls.set_confirmation = [robot](std::function<bool(const std::string&)> ask) {
    robot->set_preview_hook([ask = std::move(ask)](const ros1::MotionPreview& preview) {
      return ask(DescribePreview(preview));
    });
  };
  backend.controls = std::move(controls);
  backend.owned = std::move(real);
  return backend;
#else
  (void)scenario;
  Fail(ErrorKind::kUnsupported, "--robot ros",
       "this build has no ROS 1 backend (ETA_WITH_ROS=OFF or the ROS packages were missing); run "
       "scripts/setup and rebuild");
#endif
}

bool RosBackendBuilt() {
#ifdef ETA_HAVE_ROS
  return true;
#else
  return false;
#endif
}

}  // namespace eta::app
