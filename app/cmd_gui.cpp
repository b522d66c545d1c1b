// eta (no command) / eta gui: the workbench window; with --screenshot, the same UI drawn offscreen
// (EGL, no display) into a PNG.
#include <cstdio>
#include <filesystem>

#include "app/commands.hpp"
#include "app/scene_options.hpp"
#include "engine/core/error.hpp"
#include "engine/core/paths.hpp"
#include "sim/gl/context.hpp"
#include "ui/workbench.hpp"

namespace eta::app {

int RunGui(Args& args) {
  const auto screenshot = args.Value("--screenshot");
  const std::string size = args.ValueOr("--size", "1280x720");
  const std::string weights =
      args.ValueOr("--weights", DefaultModelPath("ggcnn_source.pt").string());
  const int steps = args.Int("--steps", 0);
  const bool help = args.Flag("--help-overlay");
  const auto catalogue = LoadCatalogue(args);
  ui::WorkbenchOptions options;
  options.scenario = ReadScenarioSettings(args, catalogue);
  args.Finish();
  options.weights = weights;
  options.screenshot_steps = steps;
  options.show_help = help;
  if (std::sscanf(size.c_str(), "%dx%d", &options.width, &options.height) != 2 ||
      options.width < 640 || options.height < 480 || options.width > 7680 ||
      options.height > 4320) {
    Fail(ErrorKind::kInvalid, "--size",
         "expected WIDTHxHEIGHT between 640x480 and 7680x4320, got '" + size + "'");
  }
  if (screenshot) {
    ui::RenderWorkbenchScreenshot(catalogue, options, *screenshot);
    std::printf("wrote %s (%dx%d)\n", screenshot->c_str(), options.width, options.height);
    return 0;
  }
  if (!sim::DisplayAvailable()) {
    Fail(ErrorKind::kResource, "gui",
         "no display: run `eta demo` or `eta gui --screenshot FILE.png` headless, or start under "
         "xvfb-run");
  }
  return ui::RunWorkbenchWindow(catalogue, options);
}

}  // namespace eta::app
