#pragma once
// --robot sim|ros for the commands that run the exploration loop: which Robot the loop drives.
// sim (default): the scenario's Bullet robot, exact instance masks, the simulator's IK.
// ros: the ROS 1 robot (sim/real_robot) configured by --config FILE (topics, tolerances, workspace
// box, dry run, speed scaling; see docs in README "Real robot (ROS 1)"), model-free depth
// segmentation (a real camera has no instance ids), the configured arm's IK, the configured
// target. Headless safety: dry-run previews are printed and confirmed on stdin (y / n / a = all
// from now / q = STOP), or all at once with --confirm-all; SIGINT is STOP (a second one kills).
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "app/args.hpp"
#include "engine/robot_binding.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::app {

inline constexpr const char* kRobotFlagsUsage = "[--robot sim|ros [--config FILE] [--confirm-all]]";

struct RobotBindingOptions {
  std::string kind = "sim";
  std::optional<std::filesystem::path> config;
  bool confirm_all = false;
};

// Reads --robot, --config, --confirm-all (call before Args::Finish).
RobotBindingOptions ReadRobotBindingOptions(Args& args);

// `simulated_reachability` is the scenario robot's; returned as is for --robot sim.
RobotBinding MakeRobotBinding(const RobotBindingOptions& options, sim::Scenario& scenario,
                              std::shared_ptr<const Reachability> simulated_reachability);

// True when this build has the ROS 1 backend.
bool RosBackendBuilt();

}  // namespace eta::app
