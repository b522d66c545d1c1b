#pragma once
// STOP and the watchdog's pause, shared by every wait of the ROS backend (camera frames, arm
// completion, gripper registers): a wait polls it every few milliseconds and gives up at once.
// STOP cancels motion until Resume(); a pause (a silent camera, arm or gripper) makes every call
// into the robot throw until Resume(). Thread-safe.
#include <mutex>
#include <optional>
#include <string>

namespace eta::ros1 {

enum class InterlockState { kClear, kStopped, kPaused };

class Interlock {
 public:
  void Stop(const std::string& message);
  void Pause(const std::string& message);  // a STOP already in force is kept
  void Clear();
  InterlockState state() const;
  std::string message() const;
  // Throws Error(kRuntime, message) when paused; returns the STOP message when stopped.
  std::optional<std::string> ThrowIfPaused() const;

 private:
  mutable std::mutex mutex_;
  InterlockState state_ = InterlockState::kClear;
  std::string message_;
};

}  // namespace eta::ros1
