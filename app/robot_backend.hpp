#pragma once
// --robot sim|ros for the commands that run the exploration loop: which Robot the loop drives.
// sim (default): the scenario's Bullet robot, exact instance masks, the simulator's IK.
// ros: the ROS 1 robot (sim/ros) configured by --config FILE (topics, tolerances, workspace box,
// dry run, speed scaling; see docs in README "Real robot (ROS 1)"), model-free depth
// segmentation (a real camera has no instance ids), the configured arm's IK, the configured
// target. Headless safety: dry-run previews are printed and confirmed on stdin (y / n / a = all
// from now / q = STOP), or all at once with --confirm-all; SIGINT is STOP (a second one kills).
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "app/args.hpp"
#include "engine/assess/reachability.hpp"
#include "engine/perception/segmenter.hpp"
#include "engine/robot.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::app {

inline constexpr const char* kRobotFlagsUsage = "[--robot sim|ros [--config FILE] [--confirm-all]]";

struct RobotBackendOptions {
  std::string kind = "sim";
  std::optional<std::filesystem::path> config;
  bool confirm_all = false;
};

// Reads --robot, --config, --confirm-all (call before Args::Finish).
RobotBackendOptions ReadRobotBackendOptions(Args& args);

struct RobotBackend {
  Robot* robot = nullptr;                            // what the loop drives
  std::shared_ptr<const Reachability> reachability;  // the driven arm's IK
  std::unique_ptr<Segmenter> segmenter;              // set when the frames have no instance ids
  std::optional<Eigen::Vector3d> target;             // where the viewpoints look on a real cell
  std::shared_ptr<void> owned;                       // keeps the real robot (and SIGINT) alive
  bool simulated() const { return owned == nullptr; }
};

// `simulated_reachability` is the scenario robot's; returned as is for --robot sim.
RobotBackend MakeRobotBackend(const RobotBackendOptions& options, sim::Scenario& scenario,
                              std::shared_ptr<const Reachability> simulated_reachability);

}  // namespace eta::app
