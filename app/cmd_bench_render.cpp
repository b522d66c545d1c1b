// eta bench render: frames per second of the RGB + depth + mask pass with readback at 640x480,
// for the default tabletop (table, one object) seen from the first viewpoint.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <vector>

#include "app/commands.hpp"
#include "app/scene_options.hpp"
#include "engine/core/error.hpp"
#include "engine/explore/viewpoints.hpp"
#include "sim/gl/context.hpp"
#include "sim/world/scene_renderer.hpp"

namespace eta::app {
namespace {

struct Stats {
  double median_ms = 0, mean_ms = 0, p90_ms = 0;
};

Stats Summarise(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  Stats s;
  s.median_ms = ms[ms.size() / 2];
  s.mean_ms = std::accumulate(ms.begin(), ms.end(), 0.0) / ms.size();
  s.p90_ms = ms[std::min(ms.size() - 1, ms.size() * 9 / 10)];
  return s;
}

}  // namespace

int RunBenchRender(Args& args) {
  const int frames = args.Int("--frames", 300);
  const bool json = args.Flag("--json");
  const auto catalogue = LoadCatalogue(args);
  const auto settings = ReadScenarioSettings(args, catalogue);
  args.Finish();
  if (frames < 10) Fail(ErrorKind::kInvalid, "--frames", "needs at least 10 frames");
  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  sim::Scenario scenario(catalogue, meshes, settings);
  const auto viewpoints = MakeViewpoints(ViewpointSettings{}, scenario.ObjectCentre());
  sim::SceneRenderer renderer;
  sim::RenderRequest request;
  request.pose = viewpoints.front().pose;
  const auto drawables = scenario.scene().Drawables();
  size_t triangles = 0;
  for (const auto& d : drawables) triangles += d.mesh->triangle_count();

  using Clock = std::chrono::steady_clock;
  std::vector<double> pass_ms, capture_ms;
  int object_pixels = 0;
  for (int i = 0; i < frames + 10; ++i) {
    const auto t0 = Clock::now();
    const sim::RenderImages images = renderer.Render(drawables, request);
    const auto t1 = Clock::now();
    if (i >= 10) pass_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    object_pixels = cv::countNonZero(images.instance_ids == static_cast<int>(scenario.object_id()));
  }
  // The camera's full capture adds the target domain's depth noise model.
  if (!scenario.robot().MoveCameraTo(viewpoints.front().pose).ok) {
    Fail(ErrorKind::kRuntime, "bench render", "viewpoint 0 unreachable");
  }
  for (int i = 0; i < std::max(10, frames / 4) + 3; ++i) {
    const auto t0 = Clock::now();
    const Frame frame = scenario.robot().camera().Capture();
    const auto t1 = Clock::now();
    if (i >= 3) capture_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  const Stats pass = Summarise(pass_ms), capture = Summarise(capture_ms);
  const std::string renderer_name = context->Describe();
  if (json) {
    std::printf(
        "{\"width\": 640, \"height\": 480, \"frames\": %d, \"triangles\": %zu, \"object\": \"%s\", "
        "\"pass_median_ms\": %.3f, \"pass_mean_ms\": %.3f, \"pass_p90_ms\": %.3f, \"fps\": %.1f, "
        "\"capture_with_noise_median_ms\": %.3f, \"object_pixels\": %d, \"renderer\": \"%s\"}\n",
        frames, triangles, settings.object.c_str(), pass.median_ms, pass.mean_ms, pass.p90_ms,
        1000.0 / pass.median_ms, capture.median_ms, object_pixels, renderer_name.c_str());
  } else {
    std::printf("renderer: %s\n", renderer_name.c_str());
    std::printf("scene: table + %s (%zu triangles), 640x480, %d frames\n", settings.object.c_str(),
                triangles, frames);
    std::printf("RGB + depth + ids with readback: median %.3f ms, mean %.3f ms, p90 %.3f ms "
                "(%.1f frames/s)\n",
                pass.median_ms, pass.mean_ms, pass.p90_ms, 1000.0 / pass.median_ms);
    std::printf("camera capture incl. depth noise model (%s domain): median %.3f ms\n",
                std::string(sim::ToString(settings.domain)).c_str(), capture.median_ms);
  }
  return 0;
}

}  // namespace eta::app
