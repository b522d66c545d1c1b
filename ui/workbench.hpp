#pragma once
// The workbench GUI. Debian's Dear ImGui 1.86 has no docking, so the layout is fixed and
// resizable: controls on the left, the 3D scene above a tabbed strip (plots, step log, session
// browser) in the middle, the camera views (inspect / annotate) on the right, a status bar at the
// bottom. The three splitters can be dragged; their positions persist in the ImGui ini file.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "engine/adapt/adaptation.hpp"
#include "engine/loop/exploration_loop.hpp"
#include "engine/robot_binding.hpp"
#include "sim/assets/catalogue.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::ui {

struct WorkbenchOptions {
  sim::ScenarioSettings scenario;
  std::string weights;  // GG-CNN weights for the loop (empty: the loop is unavailable)
  std::string encoder;  // knowledge encoder (empty: no retrieval / OPNet)
  std::function<RobotBinding(sim::Scenario&)> real_robot;  // the backend switch's real robot
  bool auto_adapt = true;                                  // adapt GNet after every finished object
  LoopSettings loop;    // the method's loop flags (width rule, peaks, epsilon); KR with an encoder
  AdaptSettings adapt;  // the adaptation flags (what is updated, rate, steps, replay, ...)
  // Source samples for replay and the forgetting measure (empty: none).
  std::filesystem::path source_cache;
  bool show_help = false;
  bool show_truth = false;   // the camera view's ground-truth toggle at start (key T)
  int screenshot_steps = 0;  // loop steps to take before a screenshot
  // Objects met before those steps: the first object runs to its end, then each of these is
  // loaded in turn at the next seed (all but the last run to their end too), so the pool holds
  // earlier objects.
  std::vector<std::string> screenshot_then;
  int width = 1280;
  int height = 720;
  // Where the live run's steps are recorded (empty: not recorded; then live views cannot be
  // annotated, recorded sessions still can).
  std::filesystem::path record_session;
  // A session to open in the browser at start, and its step to show (-1: the first).
  std::filesystem::path session;
  int session_step = -1;
  std::filesystem::path compare_session;  // a second session to compare with (browser's B)
  std::string camera_tab = "views";       // "views" or "annotate"
  std::string annotator;                  // the annotation panel's annotator (empty: "annotator1")
  std::string bottom_tab = "plots";       // "plots", "log" or "sessions"
  // The ini file the layout persists in (empty: not persisted, as for screenshots).
  std::filesystem::path layout_file;
  // > 0: the window measures itself for this many seconds per phase (idle with the overlays of two
  // loop steps, orbiting the 3D view every frame, running the loop), prints the figures and exits.
  double measure_seconds = 0.0;
  // While the loop runs the UI draws at most this many frames per second (0: uncapped): on two
  // cores every UI frame llvmpipe rasterises is CPU the loop's worker does not get.
  double max_fps_running = 30.0;
};

// Opens a window (needs a display) and runs until it is closed. Returns the process exit code.
int RunWorkbenchWindow(const sim::ObjectCatalogue& catalogue, const WorkbenchOptions& options);

// Draws the same UI into an offscreen EGL framebuffer (no display needed) once the worker has
// finished its start-up commands and `screenshot_steps` loop steps, and writes the frame as a PNG:
// the GUI's screenshot regression path.
void RenderWorkbenchScreenshot(const sim::ObjectCatalogue& catalogue,
                               const WorkbenchOptions& options, const std::string& png_path);

}  // namespace eta::ui
