#pragma once
// One captured RGB-D view: what Camera::Capture() returns in simulation and on the real robot.
#include <opencv2/core.hpp>
#include <cstdint>

#include "engine/geometry/camera.hpp"

namespace eta {

struct Frame {
  cv::Mat rgb;           // CV_8UC3, RGB order (not OpenCV's BGR), intrinsics.height x width
  cv::Mat depth;         // CV_32FC1, camera z in metres; 0 or NaN = no reading
  cv::Mat instance_ids;  // CV_32SC1 exact object ids (0 = background); empty on a real robot
  Intrinsics intrinsics;
  CameraPose pose;       // camera -> world at capture time
  double stamp_s = 0.0;  // capture time, seconds (simulated clock or ROS time)
  int64_t sequence = 0;  // increasing per camera

  bool has_instance_ids() const { return !instance_ids.empty(); }
};

}  // namespace eta
