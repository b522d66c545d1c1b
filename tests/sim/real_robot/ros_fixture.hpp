#pragma once
// A real ROS 1 master on loopback for the `ros` tests: `rosmaster --core -p PORT` on a free port,
// ROS_MASTER_URI / ROS_IP=127.0.0.1 / a temporary ROS_HOME set for this process and its children,
// stopped by its PID. One per test process (roscpp binds to one master per process; CTest runs
// each test case in its own process). Also child processes (the test robot node) by PID.
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace eta::ros1::testing {

int FreeLoopbackPort();

class ChildProcess {
 public:
  // argv[0] is the executable's path; stdout/stderr go to `log`.
  ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& log);
  ~ChildProcess();  // SIGTERM, then SIGKILL after 2 s; waits
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  pid_t pid() const { return pid_; }
  void Kill(int signal);    // sends and reaps
  void Signal(int signal);  // sends only
  // Waits up to timeout_s for the exit; the exit status, or -1 on timeout / death by a signal.
  int Wait(double timeout_s);
  bool running();

 private:
  pid_t pid_ = -1;
};

class RosMasterFixture {
 public:
  RosMasterFixture();  // starts the master and waits until it accepts connections
  ~RosMasterFixture();
  const std::filesystem::path& home() const { return home_; }
  std::string uri() const;

 private:
  std::filesystem::path home_;
  int port_ = 0;
  std::unique_ptr<ChildProcess> master_;
};

}  // namespace eta::ros1::testing
