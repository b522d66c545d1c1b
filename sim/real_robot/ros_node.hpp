#pragma once
// roscpp is a process-wide singleton (one ros::init, one master URI per process): this starts it
// once, without roscpp's own SIGINT handler (the application decides what Ctrl-C does: STOP),
// and runs the callbacks on a background spinner. The master comes from ROS_MASTER_URI.
#include <string>

namespace eta::ros1 {

// Initialises roscpp as node `name` on first call (later calls reuse it) and waits up to
// `timeout_s` for the master; throws Error(kResource) naming ROS_MASTER_URI when it is not there.
void StartRos(const std::string& name, double timeout_s);

}  // namespace eta::ros1
