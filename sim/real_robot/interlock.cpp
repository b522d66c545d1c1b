#include "sim/real_robot/interlock.hpp"

#include "engine/core/error.hpp"

namespace eta::ros1 {

void Interlock::Stop(const std::string& message) {
  std::lock_guard lock(mutex_);
  state_ = InterlockState::kStopped;
  message_ = message;
}

void Interlock::Pause(const std::string& message) {
  std::lock_guard lock(mutex_);
  if (state_ == InterlockState::kClear) {
    state_ = InterlockState::kPaused;
    message_ = message;
  }
}

void Interlock::Clear() {
  std::lock_guard lock(mutex_);
  state_ = InterlockState::kClear;
  message_.clear();
}

InterlockState Interlock::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

std::string Interlock::message() const {
  std::lock_guard lock(mutex_);
  return message_;
}

std::optional<std::string> Interlock::ThrowIfPaused() const {
  std::lock_guard lock(mutex_);
  if (state_ == InterlockState::kPaused) throw Error(ErrorKind::kRuntime, message_);
  if (state_ == InterlockState::kStopped) return message_;
  return std::nullopt;
}

}  // namespace eta::ros1
