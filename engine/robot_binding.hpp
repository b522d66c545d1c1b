#pragma once
// What the exploration loop needs from a robot backend — the Robot, its arm's reachability, a
// segmenter when its frames carry no instance ids, where its viewpoints look — plus the operator
// controls of a real robot (STOP, resume, status, dry-run confirmations). `eta explore --robot`
// and the workbench's backend switch both build one, so both drive the same loop the same way.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "engine/assess/reachability.hpp"
#include "engine/perception/segmenter.hpp"
#include "engine/robot.hpp"

namespace eta {

// Operator controls of a real robot; every member is safe to call from any thread.
struct OperatorControls {
  std::function<void()> stop;           // halt every motion now, refuse more until resume
  std::function<void()> resume;         // clear a STOP (or a watchdog pause once streams are back)
  std::function<std::string()> status;  // one line: clear / paused / stopped and why
  // Dry run: the backend asks before every motion, on the loop's thread; `ask(description)`
  // returns true to send it. Replaces the backend's previous way of asking.
  std::function<void(std::function<bool(const std::string&)> ask)> set_confirmation;
};

struct RobotBinding {
  Robot* robot = nullptr;                            // what the loop drives
  std::shared_ptr<const Reachability> reachability;  // the driven arm's IK
  std::unique_ptr<Segmenter> segmenter;              // set when the frames have no instance ids
  std::optional<Eigen::Vector3d> target;             // where the viewpoints look on a real cell
  std::shared_ptr<void> owned;                       // keeps a real robot alive
  std::optional<OperatorControls> controls;          // real robots only
  bool simulated() const { return owned == nullptr; }
};

}  // namespace eta
