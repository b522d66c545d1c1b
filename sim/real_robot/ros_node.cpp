#include "sim/real_robot/ros_node.hpp"

#include <ros/ros.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <thread>

#include "engine/core/error.hpp"

namespace eta::ros1 {

void StartRos(const std::string& name, double timeout_s) {
  // Process-wide by necessity: roscpp itself is. Created once, never mutated afterwards.
  static std::once_flag once;
  static std::unique_ptr<ros::NodeHandle> keep_alive;
  static std::unique_ptr<ros::AsyncSpinner> spinner;
  std::call_once(once, [&] {
    int argc = 1;
    char program[] = "eta";
    char* argv[] = {program, nullptr};
    ros::init(argc, argv, name, ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!ros::master::check()) {
    if (std::chrono::steady_clock::now() > deadline) {
      const char* uri = std::getenv("ROS_MASTER_URI");
      Fail(ErrorKind::kResource,
           std::string("ROS master ") + (uri ? uri : "(ROS_MASTER_URI unset)"),
           "not reachable within " + std::to_string(timeout_s) +
               " s; start roscore or set ROS_MASTER_URI");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  static std::once_flag started;
  std::call_once(started, [] {
    keep_alive = std::make_unique<ros::NodeHandle>();
    spinner = std::make_unique<ros::AsyncSpinner>(2);
    spinner->start();
  });
}

}  // namespace eta::ros1
