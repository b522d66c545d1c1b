// eta screenshot: one view of the default tabletop rendered headless (EGL, no display) to a PNG;
// with --ui, the whole workbench GUI (optionally showing a recorded session's step).
#include <cstdio>

#include "app/commands.hpp"
#include "app/scene_options.hpp"
#include "app/workbench_options.hpp"
#include "engine/core/error.hpp"
#include "engine/explore/viewpoints.hpp"
#include "sim/gl/context.hpp"
#include "sim/render/visualize.hpp"
#include "sim/scenario/overview.hpp"

namespace eta::app {

int RunScreenshot(Args& args) {
  const std::string out = args.Require("--out");
  if (args.Flag("--ui")) {
    const auto catalogue = LoadCatalogue(args);
    const ui::WorkbenchOptions options = ReadWorkbenchOptions(args, catalogue);
    args.Finish();
    ui::RenderWorkbenchScreenshot(catalogue, options, out);
    std::printf("wrote %s (workbench, %dx%d)\n", out.c_str(), options.width, options.height);
    return 0;
  }
  const std::string what = args.ValueOr("--what", "rgb");
  const int view = args.Int("--view", 0);
  const auto catalogue = LoadCatalogue(args);
  const auto settings = ReadScenarioSettings(args, catalogue);
  args.Finish();
  if (what != "rgb" && what != "depth" && what != "mask" && what != "scene") {
    Fail(ErrorKind::kInvalid, "--what", "expected rgb, depth, mask or scene, got '" + what + "'");
  }
  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  sim::Scenario scenario(catalogue, meshes, settings);
  const auto viewpoints = MakeViewpoints(ViewpointSettings{}, scenario.ObjectCentre());
  if (view < 0 || view >= static_cast<int>(viewpoints.size())) {
    Fail(ErrorKind::kInvalid, "--view",
         "expected 0.." + std::to_string(viewpoints.size() - 1) + ", got " + std::to_string(view));
  }
  if (what == "scene") {
    sim::WritePng(out, sim::RenderOverview(scenario, viewpoints, view));
    std::printf("wrote %s (overview, %s, %s domain)\n", out.c_str(), settings.object.c_str(),
                std::string(sim::ToString(settings.domain)).c_str());
    return 0;
  }
  const MotionResult moved = scenario.robot().MoveCameraTo(viewpoints[view].pose);
  if (!moved.ok) Fail(ErrorKind::kInvalid, "viewpoint " + std::to_string(view), moved.message);
  const Frame frame = scenario.robot().camera().Capture();
  if (what == "rgb") {
    sim::WritePng(out, frame.rgb);
  } else if (what == "depth") {
    sim::WritePng(out, sim::ColouriseDepth(frame.depth));
  } else {
    sim::WritePng(out,
                  sim::MaskToRgb(frame.instance_ids == static_cast<int>(scenario.object_id())));
  }
  std::printf("wrote %s (%s, view %d, %s, %s domain)\n", out.c_str(), what.c_str(), view,
              settings.object.c_str(), std::string(sim::ToString(settings.domain)).c_str());
  return 0;
}

}  // namespace eta::app
