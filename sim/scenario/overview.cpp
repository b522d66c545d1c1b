#include "sim/scenario/overview.hpp"

#include "sim/render/visualize.hpp"
#include "sim/world/scene_renderer.hpp"

namespace eta::sim {

Eigen::Vector3f ObservationGroupColour(int group) {
  static const Eigen::Vector3f kColours[] = {
      {0.95f, 0.35f, 0.25f}, {0.25f, 0.75f, 0.35f}, {0.30f, 0.55f, 0.95f}, {0.95f, 0.80f, 0.20f},
      {0.80f, 0.40f, 0.90f}, {0.20f, 0.85f, 0.85f}};
  return kColours[group % 6];
}

std::vector<LineBatch> ViewpointFrusta(const std::vector<Viewpoint>& viewpoints,
                                       const Intrinsics& intrinsics, int highlighted) {
  std::vector<LineBatch> lines;
  for (const auto& v : viewpoints) {
    const Eigen::Vector3f colour =
        v.index == highlighted ? Eigen::Vector3f(1, 1, 1) : ObservationGroupColour(v.group);
    lines.push_back(FrustumLines(intrinsics, v.pose, 0.06, colour));
  }
  return lines;
}

cv::Mat RenderOverview(const Scenario& scenario, const std::vector<Viewpoint>& viewpoints,
                       int highlighted, int width, int height) {
  SceneRenderer renderer;
  RenderRequest request;
  request.intrinsics = {width, height, 0.9 * width, 0.9 * width, width / 2.0, height / 2.0};
  const Eigen::Vector3d target = scenario.ObjectCentre() + Eigen::Vector3d(-0.18, 0.0, 0.05);
  request.pose = CameraPose::LookAt(target + Eigen::Vector3d(0.75, -0.85, 0.65), target);
  request.near_m = 0.05;
  request.far_m = 6.0;
  request.light.background = {0.12f, 0.13f, 0.16f};
  request.read_depth = request.read_ids = false;
  const auto lines = ViewpointFrusta(viewpoints, scenario.robot().sim_camera().intrinsics(), highlighted);
  return renderer.Render(scenario.Drawables(), request, lines).rgb;
}

}  // namespace eta::sim
