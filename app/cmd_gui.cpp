// eta (no command) / eta gui: the workbench window; with --screenshot, the same UI drawn offscreen
// (EGL, no display) into a PNG.
#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>

#include "app/commands.hpp"
#include "app/method_options.hpp"
#include "app/robot_binding.hpp"
#include "app/run_options.hpp"
#include "app/scene_options.hpp"
#include "app/workbench_options.hpp"
#include "engine/core/error.hpp"
#include "engine/core/paths.hpp"
#include "engine/core/strings.hpp"
#include "sim/gl/context.hpp"
#include "ui/workbench.hpp"

namespace eta::app {
namespace {

// $XDG_CONFIG_HOME/eta/workbench.ini, else ~/.config/eta/workbench.ini; empty when neither exists.
std::filesystem::path DefaultLayoutFile() {
  std::filesystem::path base;
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg != nullptr && *xdg != '\0') {
    base = xdg;
  } else if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    base = std::filesystem::path(home) / ".config";
  } else {
    return {};
  }
  std::error_code error;
  std::filesystem::create_directories(base / "eta", error);
  return error ? std::filesystem::path() : base / "eta" / "workbench.ini";
}

// A fresh directory name for the live run's session: <tmp>/eta-gui-20260131-140509-<pid>.
std::filesystem::path DefaultRecordDir() {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", &utc);
  return std::filesystem::temp_directory_path() /
         ("eta-gui-" + std::string(stamp) + "-" + std::to_string(getpid()));
}

}  // namespace

// Options shared by `eta gui` and `eta screenshot --ui`.
ui::WorkbenchOptions ReadWorkbenchOptions(Args& args, const sim::ObjectCatalogue& catalogue) {
  ui::WorkbenchOptions options;
  const std::string size = args.ValueOr("--size", "1280x720");
  options.weights = args.ValueOr("--weights", DefaultModelPath("ggcnn_source.pt").string());
  options.encoder = args.Flag("--no-knowledge")
                        ? std::string()
                        : args.ValueOr("--encoder", DefaultModelPath(kDefaultEncoderFile).string());
  // The method's flags, read as every command that runs it reads them (app/method_options.hpp).
  ReadLoopOptions(args, options.loop);
  ReadAdaptOptions(args, options.adapt);
  options.auto_adapt = options.adapt.enabled;  // --no-adapt: only "Adapt now" adapts
  // Source samples: replayed by the adaptation and scored for forgetting ("none": neither).
  const std::string source = args.ValueOr("--source-cache", DefaultSourceCache().string());
  if (source != "none") options.source_cache = source;
  options.show_truth = args.Flag("--truth");
  // The backend switch's real robot: the ROS 1 backend, configured like `eta explore --robot ros
  // --config FILE`; it connects only when the operator switches to it.
  const auto ros_config = args.Value("--ros-config");
  if (RosBackendBuilt()) {
    RobotBindingOptions ros;
    ros.kind = "ros";
    if (ros_config) ros.config = *ros_config;
    options.real_robot = [ros](sim::Scenario& scenario) {
      return MakeRobotBinding(ros, scenario, nullptr);
    };
  } else if (ros_config) {
    Fail(ErrorKind::kUnsupported, "--ros-config",
         "this build has no ROS 1 backend (ETA_WITH_ROS=OFF or the ROS packages were missing)");
  }
  options.screenshot_steps = args.Int("--steps", 0);
  if (const auto then = args.Value("--then")) options.screenshot_then = SplitList(*then);
  options.show_help = args.Flag("--help-overlay");
  if (const auto dir = args.Value("--session")) options.session = *dir;
  options.session_step = args.Int("--step", -1);
  if (const auto dir = args.Value("--compare")) options.compare_session = *dir;
  if (const auto dir = args.Value("--record")) options.record_session = *dir;
  options.camera_tab = args.ValueOr("--camera-tab", "views");
  options.annotator = args.ValueOr("--annotator", "");
  options.bottom_tab = args.ValueOr("--tab", options.session.empty() ? "plots" : "sessions");
  options.scenario = ReadScenarioSettings(args, catalogue);
  if (std::sscanf(size.c_str(), "%dx%d", &options.width, &options.height) != 2 ||
      options.width < 640 || options.height < 480 || options.width > 7680 ||
      options.height > 4320) {
    Fail(ErrorKind::kInvalid, "--size",
         "expected WIDTHxHEIGHT between 640x480 and 7680x4320, got '" + size + "'");
  }
  if (options.screenshot_steps < 0 || options.screenshot_steps > 100) {
    Fail(ErrorKind::kInvalid, "--steps", "expected 0..100");
  }
  if (options.camera_tab != "views" && options.camera_tab != "annotate") {
    Fail(ErrorKind::kInvalid, "--camera-tab",
         "expected views or annotate, got '" + options.camera_tab + "'");
  }
  if (options.bottom_tab != "plots" && options.bottom_tab != "log" &&
      options.bottom_tab != "sessions") {
    Fail(ErrorKind::kInvalid, "--tab",
         "expected plots, log or sessions, got '" + options.bottom_tab + "'");
  }
  if (options.session_step >= 0 && options.session.empty()) {
    Fail(ErrorKind::kInvalid, "--step", "needs --session DIR");
  }
  return options;
}

int RunGui(Args& args) {
  const auto screenshot = args.Value("--screenshot");
  const bool no_record = args.Flag("--no-record");
  const auto layout = args.Value("--layout");
  const double measure = args.Double("--measure", 0.0);
  const double max_fps_running = args.Double("--max-fps-running", 30.0);
  const auto catalogue = LoadCatalogue(args);
  ui::WorkbenchOptions options = ReadWorkbenchOptions(args, catalogue);
  args.Finish();
  if (screenshot) {
    ui::RenderWorkbenchScreenshot(catalogue, options, *screenshot);
    std::printf("wrote %s (%dx%d)\n", screenshot->c_str(), options.width, options.height);
    return 0;
  }
  if (!sim::DisplayAvailable()) {
    Fail(ErrorKind::kResource, "gui",
         "no display: run `eta screenshot --ui --out FILE.png` headless, or start under "
         "xvfb-run");
  }
  // The live run is recorded so every step can be annotated and replayed.
  if (options.record_session.empty() && !no_record) options.record_session = DefaultRecordDir();
  options.layout_file = layout ? std::filesystem::path(*layout) : DefaultLayoutFile();
  options.measure_seconds = measure;
  if (!(max_fps_running >= 0.0 && max_fps_running <= 1000.0))
    Fail(ErrorKind::kInvalid, "--max-fps-running", "expected 0 (uncapped) .. 1000");
  options.max_fps_running = max_fps_running;
  if (!options.record_session.empty()) {
    std::printf("recording the live run into %s\n", options.record_session.string().c_str());
  }
  return ui::RunWorkbenchWindow(catalogue, options);
}

}  // namespace eta::app
