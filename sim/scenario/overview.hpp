#pragma once
// A third-person picture of the scenario: table, object, arm and gripper, and every viewpoint's
// frustum coloured by observation group (the highlighted one in white).
#include <opencv2/core.hpp>
#include <vector>

#include "engine/explore/viewpoints.hpp"
#include "sim/render/renderer.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::sim {

// One colour per observation group (cycled).
Eigen::Vector3f ObservationGroupColour(int group);
std::vector<LineBatch> ViewpointFrusta(const std::vector<Viewpoint>& viewpoints,
                                       const Intrinsics& intrinsics, int highlighted = -1);
// Renders with a fresh renderer in the current GL context; returns CV_8UC3 RGB.
cv::Mat RenderOverview(const Scenario& scenario, const std::vector<Viewpoint>& viewpoints,
                       int highlighted = -1, int width = 960, int height = 720);

}  // namespace eta::sim
