#include "engine/assess/reachability.hpp"

#include <utility>

#include "engine/core/error.hpp"

namespace eta {

FunctionReachability::FunctionReachability(std::function<bool(const Eigen::Isometry3d&)> reachable,
                                           std::string name, GraspMotion motion)
    : Reachability(motion), reachable_(std::move(reachable)), name_(std::move(name)) {
  if (!reachable_) Fail(ErrorKind::kInvalid, "FunctionReachability", "needs a callable");
}

bool FunctionReachability::Reachable(const Eigen::Isometry3d& tcp_in_world) const {
  return reachable_(tcp_in_world);
}

bool IkReachability::Reachable(const Eigen::Isometry3d& tcp_in_world) const {
  return arm_.Reachable(tcp_in_world);
}

}  // namespace eta
